// The identifier's change detector in closed loop (ident::AdaptationSettings::change_after_steps,
// `adapt_change_after_s`), on seeded runs of the default controller with it on: it fires after
// the mass triples, and not on the paper's disturbance alone or under 2 cm of pose noise.
#include <gtest/gtest.h>

#include "anpc/recipe/run.hpp"
#include "anpc/sim/scenario.hpp"

namespace {
using namespace anpc;

long changes(const sim::Scenario& s) {
  recipe::ControllerSpec spec = recipe::tuned_controller();
  spec.adaptation.initial_covariance = 1e-3;
  spec.adapt_change_after_s = 2.0;
  const recipe::Run r = recipe::run(s, spec);
  EXPECT_FALSE(r.run.metrics.lost.has_value());
  return r.changes_detected.value_or(-1);
}

TEST(ChangeDetector, FiresOnAMassStepAndNotOnTheDisturbanceOrPoseNoise) {
  const sim::Scenario paper = sim::paper_lemniscate();
  EXPECT_EQ(changes(paper), 0);
  sim::Scenario noisy = paper;
  noisy.sensor.noise_std_position_m = 0.02;
  noisy.sensor.noise_std_heading_rad = 0.04;
  EXPECT_EQ(changes(noisy), 0);
  sim::Scenario heavier = paper;
  plant::Parameters tripled = paper.robot.parameters;
  tripled.mass_kg *= 3.0;
  heavier.robot.events = {plant::ParameterEvent{15.0, tripled}};
  EXPECT_GE(changes(heavier), 1);
}

}  // namespace
