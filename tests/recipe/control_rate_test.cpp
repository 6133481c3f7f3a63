// Any control rate (docs/control.md, "Any control rate"): the tuned controller tracks the paper's
// two cases at every sample time from 0.5 s to 0.01 s with the same settings (a horizon of 2.5 s,
// the networks learnt at the prediction step the recipe picks), the weights cost the same time
// integral at two steps, the start warns of a horizon too short and a reference too fast, and a
// model learnt at another step is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "../control/probe_solver.hpp"
#include "anpc/control/feedforward.hpp"
#include "anpc/control/nominal_predictor.hpp"
#include "anpc/control/predictive_controller.hpp"
#include "anpc/recipe/controller_spec.hpp"
#include "anpc/recipe/run.hpp"
#include "anpc/sim/scenario.hpp"
#include "anpc/trajectory/trajectory.hpp"

namespace {
using namespace anpc;

// The table of docs/control.md: RMS after 10 s per axis [mm], measured with
// `anpc track --scenario NAME --ts TS`; the bounds are 1.3 times these.
struct Row {
  const char* scenario;
  double ts_s;
  double x_mm, y_mm;
};
constexpr Row kTable[] = {
    {"lemniscate", 0.5, 1.08, 1.84},  {"lemniscate", 0.2, 0.45, 0.62},
    {"lemniscate", 0.1, 0.50, 0.67},  {"lemniscate", 0.05, 0.56, 0.71},
    {"lemniscate", 0.02, 0.60, 0.74}, {"lemniscate", 0.01, 0.61, 0.75},
    {"square", 0.5, 2.22, 2.73},      {"square", 0.2, 1.21, 1.34},
    {"square", 0.1, 1.26, 1.31},      {"square", 0.05, 1.34, 1.35},
    {"square", 0.02, 1.40, 1.38},     {"square", 0.01, 1.42, 1.39},
};
constexpr double kBound = 1.3;

sim::Scenario scenario_named(const std::string& name, double ts_s) {
  sim::Scenario s = name == "square" ? sim::paper_square() : sim::paper_lemniscate();
  s.sample_time_s = ts_s;
  return s;
}

// Under the sanitizers, one row per trajectory: the paper's rate and 10 Hz, whose controller
// samples twice per model step (the phases); the whole table is the Release build's (at 100 Hz a
// run takes minutes there).
#ifdef ANPC_SANITIZED
constexpr bool kWholeTable = false;
#else
constexpr bool kWholeTable = true;
#endif

TEST(ControlRate, TheTunedControllerTracksAtEverySampleTime) {
  // The networks are learnt at the prediction step; the runs at one step share them.
  std::map<std::pair<std::string, double>, recipe::TrainedModels> models;
  for (const Row& row : kTable) {
    const bool sampled = (row.ts_s == 0.5 && row.scenario == std::string("lemniscate")) ||
                         (row.ts_s == 0.1 && row.scenario == std::string("square"));
    if (!kWholeTable && !sampled) continue;
    SCOPED_TRACE(::testing::Message() << row.scenario << " Ts " << row.ts_s);
    const sim::Scenario s = scenario_named(row.scenario, row.ts_s);
    const recipe::ControllerSpec spec = recipe::tuned_controller();
    const double step_s = recipe::at_prediction_step(s, spec).sample_time_s;
    EXPECT_GE(step_s, row.ts_s);
    recipe::TrainedModels& m = models[{row.scenario, step_s}];
    m = recipe::train_models(s, spec, m);
    const recipe::Run r = recipe::run(s, spec, m);
    const sim::Metrics& metrics = r.run.metrics;
    ASSERT_FALSE(metrics.lost);
    // The horizon is 2.5 s at every rate (N steps of the prediction step).
    EXPECT_NEAR(r.spec.anpc.horizon * step_s, 2.5, 0.5 * step_s + 1e-9);
    EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
    const double x_mm = 1e3 * metrics.rms_after_transient.x();
    const double y_mm = 1e3 * metrics.rms_after_transient.y();
    std::printf("%-10s Ts %.2f s: RMS %.2f / %.2f mm, peak speed %.2fx, step %.1f us\n",
                row.scenario, row.ts_s, x_mm, y_mm,
                metrics.peak_speed_mps / metrics.reference_peak_speed_mps,
                metrics.compute_us_median);
    EXPECT_LT(x_mm, kBound * row.x_mm);
    EXPECT_LT(y_mm, kBound * row.y_mm);
    // Not a number that looks like success: the figures are not far below the table's either.
    EXPECT_GT(x_mm, row.x_mm / kBound);
    EXPECT_GT(y_mm, row.y_mm / kBound);
    EXPECT_EQ(metrics.velocity_reversals_whole_run, 0);
    EXPECT_LE(metrics.peak_speed_mps, 2.0 * metrics.reference_peak_speed_mps);  // the target
  }
}

// The cost of one torque profile over one horizon time, predicted at two steps with the weights
// given for 0.5 s: a time integral, so the same at both.
struct Horizon {
  control::NominalPredictor predictor;
  control::ZeroFeedforward feedforward;
  anpc_test::ProbedController controller;
  std::vector<Pose> window;

  Horizon(double step_s, int steps, double q, double r, double r_rate)
      : predictor(control::NominalPredictor::Settings{{}, step_s, 2}),
        controller(
            control::ControlContext::make(step_s, {}, control::MotionLimits::none(), {}),
            [&] {
              control::PredictiveSettings s;
              s.horizon = steps;
              s.tail_steps = 0;
              s.weight_step_s = 0.5;
              s.q = q;
              s.q_theta = q;
              s.r = r;
              s.r_rate = r_rate;
              s.q_v = 0.0;
              return s;
            }(),
            predictor, feedforward),
        window(static_cast<std::size_t>(controller.horizon()) + 1) {}

  // J1 of corrections tau(t) over the horizon, the robot at rest at the origin, the reference
  // `offset` from it, `last` the torques applied before.
  double cost(const Pose& offset, const Torques& last, const std::function<Torques(double)>& tau) {
    const double step_s = controller.context().sample_time_s;
    controller.reset(Pose::Zero());
    for (Pose& p : window) p = offset;
    control::ControlInput input;
    input.reference = window;
    input.last_applied = last;
    controller.set_up(input);
    Eigen::VectorXd u(2 * controller.settings().horizon);
    for (int i = 0; i < controller.settings().horizon; ++i) u.segment<2>(2 * i) = tau(i * step_s);
    return controller.problem().evaluate(u, control::HorizonProblem::Derivatives::None);
  }
};

TEST(ControlRate, TheWeightsCostTheSameTimeIntegralAtTwoSteps) {
  // A constant pose error, no torque (the robot stays at rest): the error weights.
  {
    Horizon coarse(0.5, 4, 3.0, 0.0, 0.0), fine(0.25, 8, 3.0, 0.0, 0.0);
    const Pose offset(0.02, -0.01, 0.05);
    const auto none = [](double) { return Torques::Zero(); };
    const double a = coarse.cost(offset, Torques::Zero(), none);
    const double b = fine.cost(offset, Torques::Zero(), none);
    EXPECT_GT(a, 0.0);
    EXPECT_NEAR(a, b, 1e-12 * a);
  }
  // A held torque, applied before too (no jump), the error weights negligible: the effort.
  {
    Horizon coarse(0.5, 4, 1e-12, 0.7, 0.0), fine(0.25, 8, 1e-12, 0.7, 0.0);
    const Torques held(0.03, -0.02);
    const auto constant = [&](double) { return held; };
    const double a = coarse.cost(Pose::Zero(), held, constant);
    const double b = fine.cost(Pose::Zero(), held, constant);
    EXPECT_NEAR(a, 0.5 * 0.7 * held.squaredNorm() * 4, 1e-6 * a);
    EXPECT_NEAR(a, b, 1e-6 * a);
  }
  // A torque ramp from zero: the rate weight (the rate is the same at both steps).
  {
    Horizon coarse(0.5, 4, 1e-12, 0.0, 0.9), fine(0.25, 8, 1e-12, 0.0, 0.9);
    const Torques slope(0.04, 0.01);  // [N m / s]
    const auto ramp = [&](double t) { return Torques((t + 0.5) * slope); };
    const auto ramp_fine = [&](double t) { return Torques((t + 0.25) * slope); };
    const double a = coarse.cost(Pose::Zero(), Torques::Zero(), ramp);
    const double b = fine.cost(Pose::Zero(), Torques::Zero(), ramp_fine);
    // Each step's jump is slope * step: 1/2 r_rate (0.5 / step) sum (slope step)^2 = 1/2 r_rate
    // 0.5 |slope|^2 T, with T = 2 s.
    EXPECT_NEAR(a, 0.5 * 0.9 * 0.5 * slope.squaredNorm() * 2.0, 1e-6 * a);
    EXPECT_NEAR(a, b, 1e-6 * a);
  }
}

TEST(ControlRate, TheStartWarnsOfAShortHorizonAndOfAReferenceTooFast) {
  const sim::Scenario s = scenario_named("lemniscate", 0.01);
  const auto reference = sim::make_trajectory(s.trajectory);
  recipe::ControllerSpec spec = recipe::tuned_controller();
  {
    recipe::ControllerSpec resolved = spec;
    resolved.apply_scenario(s);
    EXPECT_TRUE(recipe::start_warnings(s, resolved, *reference).empty());
  }
  {
    // Five steps of the sample time: 0.05 s.
    recipe::ControllerSpec resolved = spec;
    resolved.anpc.horizon = 5;
    resolved.anpc.prediction_step_s = 0.01;
    resolved.apply_scenario(s);
    const auto w = recipe::start_warnings(s, resolved, *reference);
    ASSERT_EQ(w.size(), 1U);
    EXPECT_NE(w[0].find("0.05 s"), std::string::npos) << w[0];
    EXPECT_NE(w[0].find("--horizon-s"), std::string::npos) << w[0];
  }
  {
    recipe::ControllerSpec resolved = spec;
    resolved.context.motion.max_speed_mps = 0.1;  // the lemniscate reaches 0.27 m/s
    resolved.apply_scenario(s);
    const auto w = recipe::start_warnings(s, resolved, *reference);
    ASSERT_EQ(w.size(), 1U);
    EXPECT_NE(w[0].find("--max-speed"), std::string::npos) << w[0];
  }
  {
    // The square's corners turn within a sample; over the window the reference is slow enough.
    const sim::Scenario square = scenario_named("square", 0.01);
    recipe::ControllerSpec resolved = spec;
    resolved.apply_scenario(square);
    EXPECT_TRUE(
        recipe::start_warnings(square, resolved, *sim::make_trajectory(square.trajectory)).empty());
    resolved.context.motion.max_angular_speed_radps = 1.0;  // a corner is pi / 2 within 0.5 s
    const auto w =
        recipe::start_warnings(square, resolved, *sim::make_trajectory(square.trajectory));
    ASSERT_EQ(w.size(), 1U);
    EXPECT_NE(w[0].find("--max-angular-speed"), std::string::npos) << w[0];
  }
}

TEST(ControlRate, TheStartWarnsOfAStartBeyondTheLostBound) {
  sim::Scenario s = scenario_named("lemniscate", 0.1);
  const auto reference = sim::make_trajectory(s.trajectory);
  recipe::ControllerSpec spec = recipe::tuned_controller();
  spec.apply_scenario(s);
  s.initial_pose = reference->pose(0.0) + Pose(0.9, 0.6, 0.0);  // 1.08 m off, the bound 1 m
  const auto w = recipe::start_warnings(s, spec, *reference);
  ASSERT_EQ(w.size(), 1U);
  EXPECT_NE(w[0].find("1.08 m from the reference"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("lost_position_error_m"), std::string::npos) << w[0];
  s.lost_position_error_m = 2.0;
  EXPECT_TRUE(recipe::start_warnings(s, spec, *reference).empty());
}

TEST(ControlRate, TheStartWarnsOfARunShorterThanItsTransient) {
  sim::Scenario s = scenario_named("lemniscate", 0.5);
  const auto reference = sim::make_trajectory(s.trajectory);
  recipe::ControllerSpec spec = recipe::tuned_controller();
  spec.apply_scenario(s);
  s.duration_s = 4.0;  // the transient is 10 s
  const auto w = recipe::start_warnings(s, spec, *reference);
  ASSERT_EQ(w.size(), 1U);
  EXPECT_NE(w[0].find("lasts 4 s, less than the transient of 10 s"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("--transient"), std::string::npos) << w[0];
  s.duration_s = 10.0;  // its last sample is after the transient
  EXPECT_TRUE(recipe::start_warnings(s, spec, *reference).empty());
}

TEST(ControlRate, AModelOfAnotherStepIsRefusedNamingBoth) {
  const sim::Scenario coarse = scenario_named("lemniscate", 0.5);
  const recipe::ControllerSpec spec = recipe::tuned_controller();
  recipe::TrainedModels at_half = recipe::train_models(coarse, spec);
  ASSERT_TRUE(at_half.identifier);
  EXPECT_DOUBLE_EQ(at_half.identifier->sample_time_s, 0.5);
  const sim::Scenario fine = scenario_named("lemniscate", 0.02);
  for (const bool feedforward_only : {false, true}) {
    recipe::TrainedModels given = at_half;
    if (feedforward_only) given.identifier.reset();
    try {
      (void)recipe::train_models(fine, spec, given);
      ADD_FAILURE() << "a model of another step was taken";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("0.5 s"), std::string::npos) << what;
      EXPECT_NE(what.find("0.2 s"), std::string::npos) << what;
    }
  }
  // With the prediction step set to the model's, the controller uses it at 50 Hz.
  recipe::ControllerSpec at_model = spec;
  at_model.anpc.prediction_step_s = 0.5;
  const recipe::Run r = recipe::run(fine, at_model, at_half);
  EXPECT_FALSE(r.run.metrics.lost);
  EXPECT_EQ(r.spec.anpc.horizon, 5);
}

}  // namespace
