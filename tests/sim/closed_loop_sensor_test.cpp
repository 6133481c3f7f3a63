// The closed loop hands controllers only what the sensor measures. Each controller is run in
// closed loop behind a noisy, late sensor with encoders, then a fresh copy of it is fed the
// recorded measurements alone (pose, wheel speeds, the torques it applied, the reference): it
// must give the same torques to the bit, so nothing else of the plant reached it. And the delay
// is compensated: on the exact model without noise, a run one or two samples late tracks like
// the run on time.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <vector>

#include "anpc/control/baselines/kanayama.hpp"
#include "anpc/control/baselines/linear_mpc.hpp"
#include "anpc/control/feedforward.hpp"
#include "anpc/control/nominal_predictor.hpp"
#include "anpc/control/predictive_controller.hpp"
#include "anpc/sim/closed_loop.hpp"
#include "anpc/sim/scenario.hpp"

namespace {
using namespace anpc;

// A controller with everything it owns, made anew for each run.
struct Built {
  std::unique_ptr<control::Predictor> predictor;
  std::unique_ptr<control::Feedforward> feedforward;
  std::unique_ptr<control::Controller> controller;
};
using Factory = std::function<Built(const sim::Scenario&)>;

// The tuned preset's weights without its speed weight.
control::PredictiveSettings predictive_settings() {
  control::PredictiveSettings p;
  p.q_v = 0.0;
  return p;
}

// The scenario's sampling, nominal robot and estimator, with no limits on the torques.
control::ControlContext context_of(const sim::Scenario& s) {
  return control::ControlContext::make(s.sample_time_s, {}, {}, s.robot.parameters,
                                       sim::estimator_settings(s));
}

Built anpc_nominal(const sim::Scenario& s) {
  Built b;
  b.predictor = std::make_unique<control::NominalPredictor>(
      control::NominalPredictor::Settings{s.robot.parameters, s.sample_time_s, 2});
  b.feedforward =
      std::make_unique<control::ModelInverseFeedforward>(s.robot.parameters, s.sample_time_s);
  b.controller = std::make_unique<control::PredictiveController>(
      context_of(s), predictive_settings(), *b.predictor, *b.feedforward);
  return b;
}

// A baseline with its defaults, on the scenario's sampling, nominal robot and estimator.
template <typename Baseline>
Built baseline(const sim::Scenario& s) {
  Built b;
  b.controller = std::make_unique<Baseline>(context_of(s));
  return b;
}

sim::Scenario real_sensor(std::optional<estimation::EstimatorKind> kind) {
  sim::Scenario s = sim::paper_lemniscate();
  s.duration_s = 20.0;
  s.sensor.noise_std_position_m = 0.01;
  s.sensor.noise_std_heading_rad = 0.02;
  s.sensor.delay_samples = 1;
  s.sensor.dropout_probability = 0.1;
  s.sensor.encoders = {true, 0.05, 512};
  s.estimator_kind = kind;
  return s;
}

TEST(ClosedLoopSensor, ControllersSeeOnlyTheMeasurements) {
  const std::pair<const char*, Factory> factories[] = {
      {"anpc (nominal)", anpc_nominal},
      {"kanayama", baseline<control::Kanayama>},
      {"linear-mpc", baseline<control::LinearMpc>}};
  for (const auto kind : {estimation::EstimatorKind::Ekf, estimation::EstimatorKind::None}) {
    const sim::Scenario s = real_sensor(kind);
    const auto reference = sim::make_trajectory(s.trajectory);
    const sim::ClosedLoopSettings settings = sim::closed_loop_settings(s, *reference);
    for (const auto& [name, make] : factories) {
      SCOPED_TRACE(std::string(name) + ", estimator " + std::string(estimation::to_string(kind)));
      Built closed = make(s);
      const sim::RunResult run = sim::run_closed_loop(settings, *reference, *closed.controller);
      int arrived = 0, differing = 0;
      for (const auto& r : run.samples) {
        if (!r.measured.allFinite()) continue;
        ++arrived;
        if ((r.measured - r.state.pose()).cwiseAbs().minCoeff() > 0.0) ++differing;
      }
      // The plant's state is never what the controller is given.
      EXPECT_GT(arrived, static_cast<int>(run.samples.size()) / 2);
      EXPECT_EQ(differing, arrived);

      Built replay = make(s);
      replay.controller->reset(settings.initial_pose);
      std::vector<Pose> window(static_cast<std::size_t>(replay.controller->horizon()) + 1);
      Torques last = Torques::Zero();
      for (std::size_t k = 0; k < run.samples.size(); ++k) {
        const sim::SampleRecord& r = run.samples[k];
        reference->sample_window(static_cast<int>(k), s.sample_time_s, window);
        control::ControlInput in;
        in.t_s = r.t_s;
        in.measured_pose = r.measured;
        in.has_wheel_speeds = r.has_wheel_speeds;
        in.wheel_speeds_radps = r.wheel_speeds_radps;
        in.reference = window;
        in.last_applied = last;
        control::ControlOutput out;
        (void)replay.controller->step(in, out);
        ASSERT_EQ(out.tau_ref, r.tau_ref) << "sample " << k;
        ASSERT_EQ(out.tau_feedback, r.tau_feedback) << "sample " << k;
        ASSERT_EQ(out.estimated_pose, r.estimated) << "sample " << k;
        last = r.tau;
      }
    }
  }
}

// The lemniscate on the exact model (no disturbance), the pose `delay` samples late, the EKF.
sim::Scenario late_on_exact_model(int delay) {
  sim::Scenario s = sim::paper_lemniscate();
  s.duration_s = 25.0;
  s.robot.disturbance = plant::Disturbance::none();
  s.sensor.delay_samples = delay;
  s.estimator_kind = estimation::EstimatorKind::Ekf;
  return s;
}

TEST(ClosedLoopSensor, AKnownDelayIsCompensated) {
  // The exact model: no disturbance, the nominal predictor is the plant; no noise. The
  // estimate at every sample is then the plant's state whether the pose arrives on time or
  // late, and so are the torques and the run.
  const auto run_with_delay = [](int delay) {
    const sim::Scenario s = late_on_exact_model(delay);
    const auto reference = sim::make_trajectory(s.trajectory);
    Built b = anpc_nominal(s);
    return sim::run_closed_loop(sim::closed_loop_settings(s, *reference), *reference,
                                *b.controller);
  };
  const sim::RunResult on_time = run_with_delay(0);
  for (int delay : {1, 2}) {
    SCOPED_TRACE(delay);
    const sim::RunResult late = run_with_delay(delay);
    ASSERT_EQ(late.samples.size(), on_time.samples.size());
    double worst = 0.0;
    for (std::size_t k = 0; k < late.samples.size(); ++k) {
      worst = std::max(
          worst,
          (late.samples[k].state.pose() - on_time.samples[k].state.pose()).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst, 1e-5) << "the late run departs from the run on time";
    // Without the compensation (the estimator told of no delay) the late run is visibly worse.
    const sim::Scenario s = late_on_exact_model(delay);
    const auto reference = sim::make_trajectory(s.trajectory);
    sim::ClosedLoopSettings settings = sim::closed_loop_settings(s, *reference);
    sim::Scenario unaware = s;
    unaware.sensor.delay_samples = 0;
    control::PredictiveSettings p = predictive_settings();
    control::NominalPredictor model({s.robot.parameters, s.sample_time_s, 2});
    control::ModelInverseFeedforward ff(s.robot.parameters, s.sample_time_s);
    control::PredictiveController c(context_of(unaware), p, model, ff);
    const sim::RunResult blind = sim::run_closed_loop(settings, *reference, c);
    EXPECT_FALSE(late.metrics.lost.has_value());
    // It loses the robot (the run stops there), or tracks ten times worse.
    if (!blind.metrics.lost) {
      EXPECT_GT(blind.metrics.rms_after_transient.head<2>().norm(),
                10.0 * std::max(late.metrics.rms_after_transient.head<2>().norm(), 1e-6));
    } else {
      EXPECT_LT(blind.samples.size(), late.samples.size());
      EXPECT_GT(blind.samples.back().error.head<2>().norm(), settings.lost_position_error_m);
    }
  }
}

}  // namespace
