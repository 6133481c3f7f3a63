// The headline figures of the README, guarded: the paper's four cases (the default run, `make
// demo`, is the lemniscate at N = 5) and the rows of "Behind a real sensor" at seed 1. A figure
// that moves past its bound fails here, whatever the README says: the bounds are 1.2 times the
// figures measured (the README's tables for the paper's cases; the seed-1 runs below for the
// sensor rows), every MSE stays below the paper's, and anpc stays ahead of the best baseline
// where the README says it is.
#include <gtest/gtest.h>

#include <string>

#include "anpc/recipe/run.hpp"
#include "anpc/sim/scenario.hpp"
#include "tool/paper_figures.hpp"

namespace {
using namespace anpc;

constexpr double kBound = 1.2;  // how far a figure may move before the test fails

recipe::ControllerSpec controller(recipe::ControllerKind kind, int horizon) {
  recipe::ControllerSpec spec = recipe::tuned_controller();
  spec.kind = kind;
  spec.anpc.horizon = horizon;
  return spec;
}

double position_rms_mm(const sim::Metrics& m) {
  return 1e3 * m.rms_after_transient.head<2>().norm();
}

struct PaperCase {
  std::string name;
  int horizon;
  Pose mse;            // the README's "Results against the paper"
  double position_mm;  // |(x, y)| of its RMS after the transient
  double peak_speed_mps;
};

TEST(Headline, ThePapersFourCasesStayBelowThePaperAndWithinTheirBounds) {
  const std::vector<PaperCase> cases = {
      {"lemniscate", 1, Pose(0.00014, 0.00215, 0.00266), 3.20, 0.442},
      {"lemniscate", 5, Pose(0.00003, 0.00160, 0.00200), 2.13, 0.502},
      {"square", 1, Pose(0.00003, 0.00062, 0.02069), 9.73, 0.067},
      {"square", 5, Pose(0.00001, 0.00021, 0.02019), 3.52, 0.092},
  };
  recipe::TrainedModels models;  // the two cases share the robot, its seed and Ts: one training
  for (const PaperCase& c : cases) {
    SCOPED_TRACE(c.name + ", N = " + std::to_string(c.horizon));
    const sim::Scenario s = c.name == "lemniscate" ? sim::paper_lemniscate() : sim::paper_square();
    const recipe::Run r =
        recipe::run(s, controller(recipe::ControllerKind::Anpc, c.horizon), models);
    models = r.models;
    const sim::Metrics& m = r.run.metrics;
    ASSERT_FALSE(m.lost.has_value());
    const Pose paper = *tool::paper_mse(c.name, c.horizon);
    for (int i = 0; i < 3; ++i) {
      EXPECT_LT(m.mse[i], paper[i]) << "component " << i << ": the paper's figure is beaten";
      // The README rounds to 5 decimals: a figure that prints as 0.00001 may be up to 0.000015.
      EXPECT_LE(m.mse[i], kBound * (c.mse[i] + 5e-6)) << "component " << i;
    }
    EXPECT_LE(position_rms_mm(m), kBound * c.position_mm);
    EXPECT_EQ(m.velocity_reversals_whole_run, 0);
    EXPECT_LE(m.peak_speed_mps, kBound * c.peak_speed_mps);
  }
}

struct SensorRow {
  std::string name;
  double noise_m, noise_rad;
  int delay;
  double lemniscate_mm, square_mm;  // anpc's |(x, y)| RMS after the transient, seed 1
};

TEST(Headline, BehindARealSensorAnpcStaysAheadOfTheBaselinesAndWithinItsBounds) {
  // Measured at seed 1 (N = 5): anpc, then the best of linear MPC and Kanayama, |(x, y)| [mm]:
  // noise 1 cm: lemniscate 7.28 against 8.62, square 5.47 against 7.46; one sample late (the
  // speed weights in full behind it): lemniscate 4.47 against 5.08, square 5.32 against 7.63.
  const std::vector<SensorRow> rows = {
      {"pose noise 1 cm / 0.02 rad", 0.01, 0.02, 0, 7.28, 5.47},
      {"pose 1 sample late", 0.0, 0.0, 1, 4.47, 5.32},
  };
  for (const SensorRow& row : rows) {
    recipe::TrainedModels models;
    for (const std::string name : {"lemniscate", "square"}) {
      SCOPED_TRACE(row.name + ", " + name);
      sim::Scenario s = name == "lemniscate" ? sim::paper_lemniscate() : sim::paper_square();
      s.sensor.noise_std_position_m = row.noise_m;
      s.sensor.noise_std_heading_rad = row.noise_rad;
      s.sensor.delay_samples = row.delay;
      const recipe::Run anpc = recipe::run(s, controller(recipe::ControllerKind::Anpc, 5), models);
      models = anpc.models;
      ASSERT_FALSE(anpc.run.metrics.lost.has_value());
      const double ours = position_rms_mm(anpc.run.metrics);
      EXPECT_LE(ours, kBound * (name == "lemniscate" ? row.lemniscate_mm : row.square_mm));
      for (const auto kind :
           {recipe::ControllerKind::LinearMpc, recipe::ControllerKind::Kanayama}) {
        const recipe::Run baseline = recipe::run(s, controller(kind, 5));
        EXPECT_LT(ours, position_rms_mm(baseline.run.metrics)) << recipe::to_string(kind);
      }
    }
  }
}

}  // namespace
