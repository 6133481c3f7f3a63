// The closed loop's metrics and its honest failure: the reversal counts over the whole run and
// after the transient and the peak speeds, against hand-made samples; a run that loses the robot
// stops at that sample and says why; and every controller keeps to the speed limits
// (control/motion_limits.hpp) on the plant, from a start far off the path.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "../control/predictive_support.hpp"
#include "anpc/control/baselines/kanayama.hpp"
#include "anpc/control/baselines/linear_mpc.hpp"
#include "anpc/control/feedforward.hpp"
#include "anpc/control/nominal_predictor.hpp"
#include "anpc/control/predictive_controller.hpp"
#include "anpc/ident/identifier.hpp"
#include "anpc/sim/closed_loop.hpp"
#include "anpc/sim/metric_table.hpp"
#include "anpc/sim/scenario.hpp"
#include "anpc/trajectory/trajectory.hpp"

namespace {
using namespace anpc;

std::vector<sim::SampleRecord> samples_with_speeds(const std::vector<double>& v, double ts) {
  std::vector<sim::SampleRecord> samples(v.size());
  for (std::size_t k = 0; k < v.size(); ++k) {
    samples[k].t_s = static_cast<double>(k) * ts;
    samples[k].state.v_mps = v[k];
    samples[k].state.omega_radps = -0.1 * static_cast<double>(k);
    // The reference moves 0.1 m per sample, 0.3 m over the third.
    const double x = 0.1 * static_cast<double>(k) + (k >= 3 ? 0.2 : 0.0);
    samples[k].reference = Pose(x, 0.0, 0.0);
  }
  return samples;
}

TEST(ClosedLoopMetrics, ReversalsAreCountedOverTheWholeRunAndAfterTheTransient) {
  // t = 0 .. 4.5 s at Ts = 0.5: forward, backward (a reversal), a stop within the 1 mm/s dead
  // band (not one), backward again (still none), forward (a reversal, after the transient),
  // creeping at -0.5 mm/s (not one), forward.
  const std::vector<double> v{0.0, 0.3, -0.2, 0.0005, -0.1, -0.05, 0.2, -0.0005, 0.1, 0.1};
  const sim::Metrics m = sim::compute_metrics(samples_with_speeds(v, 0.5), 2.0);
  EXPECT_EQ(m.velocity_reversals_whole_run, 2);
  EXPECT_EQ(m.velocity_reversals_after_transient, 1);  // t >= 2 s: -0.1, -0.05, 0.2, ...
  EXPECT_DOUBLE_EQ(m.peak_speed_mps, 0.3);
  EXPECT_DOUBLE_EQ(m.peak_angular_speed_radps, 0.9);
  EXPECT_NEAR(m.reference_peak_speed_mps, 0.6, 1e-12);  // 0.3 m over 0.5 s
  EXPECT_EQ(m.motion_limited_samples, 0);
  EXPECT_FALSE(m.lost.has_value());
  // A transient longer than the run: nothing after it.
  EXPECT_EQ(
      sim::compute_metrics(samples_with_speeds(v, 0.5), 100.0).velocity_reversals_after_transient,
      0);
}

// The metrics table: one row per figure, names and places unique, every stored figure's getter
// returning what its setter was given, the derived ones computed from the others.
TEST(MetricTable, EveryStoredFigureReadsBackAsItWasSet) {
  std::set<std::string_view> names, places;
  sim::Metrics m;
  double value = 1.0;
  for (const auto& c : sim::metric_columns()) {
    EXPECT_TRUE(names.insert(c.name).second) << c.name;
    EXPECT_TRUE(places.insert(c.json_pointer).second) << c.json_pointer;
    EXPECT_EQ(c.json_pointer.front(), '/') << c.name;
    EXPECT_FALSE(c.what.empty()) << c.name;
    EXPECT_EQ(c.what.find('|'), std::string_view::npos) << c.name;  // a cell of the docs' table
    ASSERT_NE(c.get, nullptr) << c.name;
    EXPECT_EQ(sim::find_metric(c.name), &c);
    if (c.set == nullptr) continue;
    // A value of the figure's kind that no other figure has.
    const double v = c.kind == sim::MetricKind::LossReason ? 3.0 : (value += 1.0);
    ASSERT_TRUE(c.accepts(v)) << c.name;
    c.set(m, v);
  }
  EXPECT_EQ(sim::find_metric("no_such_figure"), nullptr);
  EXPECT_THROW((void)sim::metric("no_such_figure"), std::out_of_range);
  // The wall-clock figures come last, so that a table without them is its first columns.
  bool clock = false;
  for (const auto& c : sim::metric_columns()) {
    EXPECT_TRUE(c.wall_clock || !clock) << c.name << " after a wall-clock figure";
    clock = clock || c.wall_clock;
  }
  EXPECT_TRUE(clock);
  ASSERT_TRUE(m.lost.has_value());  // tracking_lost_at_s and its reason make a loss
  EXPECT_EQ(m.lost->reason, sim::LossReason::Flipped);
  value = 1.0;
  for (const auto& c : sim::metric_columns()) {
    if (c.set == nullptr) continue;
    const double v = c.kind == sim::MetricKind::LossReason ? 3.0 : (value += 1.0);
    EXPECT_EQ(c.get(m), v) << c.name;
  }
  // Derived: the position RMS (+inf once lost) and the iteration-limit fraction.
  EXPECT_EQ(sim::find_metric("position_rms_after_m")->get(m),
            std::numeric_limits<double>::infinity());
  m.lost.reset();
  EXPECT_DOUBLE_EQ(sim::find_metric("position_rms_after_m")->get(m),
                   std::hypot(m.rms_after_transient.x(), m.rms_after_transient.y()));
  EXPECT_DOUBLE_EQ(sim::find_metric("max_iterations_fraction")->get(m),
                   m.max_iterations_fraction());
  EXPECT_TRUE(std::isnan(sim::find_metric("tracking_lost_at_s")->get(m)));
  EXPECT_TRUE(std::isnan(sim::find_metric("tracking_lost_reason")->get(m)));
}

TEST(MetricTable, AValueOutsideItsKindIsRefused) {
  const auto* reversals = sim::find_metric("velocity_reversals_whole_run");
  EXPECT_TRUE(reversals->accepts(3));
  for (double bad : {-1.0, 2.5, std::nan("")}) EXPECT_FALSE(reversals->accepts(bad)) << bad;
  const auto* reason = sim::find_metric("tracking_lost_reason");
  EXPECT_TRUE(reason->accepts(std::nan("")));
  EXPECT_TRUE(reason->accepts(static_cast<double>(sim::LossReason::LeftFloor)));
  EXPECT_FALSE(reason->accepts(static_cast<double>(sim::LossReason::LeftFloor) + 1));
  EXPECT_TRUE(sim::find_metric("mse_x")->accepts(std::numeric_limits<double>::infinity()));
}

// docs/metrics.md's table is the metrics table: a row per figure, in its order, with its name,
// its place in metrics.json, its unit and what it is. On a difference the test prints the rows.
TEST(MetricTable, TheDocsListEveryFigure) {
  std::string expected;
  for (const auto& c : sim::metric_columns()) {
    expected += "| `" + std::string(c.name) + "` | `" + std::string(c.json_pointer) + "` | " +
                (c.unit.empty() ? std::string("–") : std::string(c.unit)) + " | " +
                std::string(c.what) + " |\n";
  }
  std::ifstream in(std::filesystem::path(ANPC_SOURCE_DIR) / "docs" / "metrics.md");
  ASSERT_TRUE(in) << "docs/metrics.md";
  std::string documented, line;
  while (std::getline(in, line)) {
    if (line.rfind("| `", 0) == 0) documented += line + "\n";
  }
  EXPECT_EQ(documented, expected) << "docs/metrics.md's rows should be:\n" << expected;
}

TEST(ClosedLoopMetrics, TheIterationLimitFractionCountsTheSteps) {
  std::vector<sim::SampleRecord> samples = samples_with_speeds(std::vector<double>(10, 0.1), 0.5);
  for (int k = 0; k < 3; ++k) samples[static_cast<std::size_t>(k)].status = Status::MaxIterations;
  samples[4].motion_limited = true;
  const sim::Metrics m = sim::compute_metrics(samples, 0.0);
  EXPECT_DOUBLE_EQ(m.max_iterations_fraction(), 0.3);
  EXPECT_EQ(m.motion_limited_samples, 1);
}

// A controller that applies no torque and reports the pose it is given: the robot stays put.
class Idle final : public control::Controller {
 public:
  explicit Idle(int lose_estimate_at = -1) : lose_at_(lose_estimate_at) {}
  void reset(const Pose&) override { k_ = 0; }
  Status step(const control::ControlInput& input,
              control::ControlOutput& output) noexcept override {
    output = {};
    output.estimated_pose = input.measured_pose;
    if (k_++ == lose_at_) output.estimated_pose.x() = std::numeric_limits<double>::quiet_NaN();
    return output.status;
  }
  [[nodiscard]] int horizon() const override { return 1; }
  [[nodiscard]] std::string_view name() const override { return "idle"; }

 private:
  int lose_at_;
  int k_ = 0;
};

sim::ClosedLoopSettings line_settings() {
  sim::ClosedLoopSettings s;
  s.sample_time_s = 0.5;
  s.duration_s = 30.0;
  s.robot.disturbance = plant::Disturbance{};
  return s;
}

TEST(ClosedLoop, ARunStopsWhereThePositionErrorPassesTheBound) {
  // The reference leaves a robot that does not move at 0.1 m/s: 1 m away at t = 10 s.
  const trajectory::Line line;
  Idle idle;
  const sim::ClosedLoopSettings settings = line_settings();
  const sim::RunResult r = sim::run_closed_loop(settings, line, idle);
  ASSERT_TRUE(r.metrics.lost.has_value());
  const sim::TrackingLoss& loss = *r.metrics.lost;
  EXPECT_EQ(loss.reason, sim::LossReason::PositionError);
  // The first sample beyond 1 m is t = 10.5 s (at 10 s the error is exactly 1 m, not beyond).
  EXPECT_DOUBLE_EQ(loss.t_s, 10.5);
  EXPECT_NEAR(loss.position_error_m, 1.05, 1e-12);
  EXPECT_EQ(loss.bound_m, 1.0);
  ASSERT_EQ(r.samples.size(), 22U);  // t = 0 .. 10.5 s, and no further
  EXPECT_EQ(r.samples.back().t_s, 10.5);
  EXPECT_EQ(r.metrics.samples, 22);
  EXPECT_EQ(loss.window_samples, 10);  // t = 5.5 .. 10 s, the samples before it within 5 s
  EXPECT_EQ(sim::describe(loss),
            "the position error 1.05 m passed the bound of 1 m at t = 10.5 s; in the 5 s before "
            "it, no torque, speed or iteration limit was active and no wheel slipped");
  // The bound is a setting; without one the run goes to its end.
  sim::ClosedLoopSettings relaxed = settings;
  relaxed.lost_position_error_m = 2.5;
  EXPECT_DOUBLE_EQ(sim::run_closed_loop(relaxed, line, idle).metrics.lost->t_s, 25.5);
  relaxed.lost_position_error_m = std::numeric_limits<double>::infinity();
  const sim::RunResult whole = sim::run_closed_loop(relaxed, line, idle);
  EXPECT_FALSE(whole.metrics.lost.has_value());
  EXPECT_EQ(whole.samples.size(), 61U);
  relaxed.lost_position_error_m = 0.0;
  EXPECT_THROW((void)sim::run_closed_loop(relaxed, line, idle), std::invalid_argument);
}

// A controller that drives backwards as hard as it can, on its iteration limit, with its torques
// changed by the speed limits: a loss names each cause and the setting to change.
class Reverser final : public control::Controller {
 public:
  void reset(const Pose&) override {}
  Status step(const control::ControlInput& input,
              control::ControlOutput& output) noexcept override {
    output = {};
    output.estimated_pose = input.measured_pose;
    output.tau = Torques(-1.0, -1.0);
    output.motion_limited = true;
    output.status = Status::MaxIterations;
    return output.status;
  }
  [[nodiscard]] int horizon() const override { return 1; }
  [[nodiscard]] std::string_view name() const override { return "reverser"; }
};

// The line at torque limits of 0.01 N m.
sim::ClosedLoopSettings limited_line_settings() {
  sim::ClosedLoopSettings settings = line_settings();
  settings.robot.limits.max_abs_right_Nm = 0.01;
  settings.robot.limits.max_abs_left_Nm = 0.01;
  return settings;
}

TEST(ClosedLoop, ALossNamesTheLimitsActiveBeforeItAndTheirSettings) {
  const trajectory::Line line;
  Reverser reverser;
  const sim::RunResult r = sim::run_closed_loop(limited_line_settings(), line, reverser);
  ASSERT_TRUE(r.metrics.lost.has_value());
  const sim::TrackingLoss& loss = *r.metrics.lost;
  EXPECT_GT(loss.window_samples, 0);
  EXPECT_EQ(loss.torque_limited, loss.window_samples);
  EXPECT_EQ(loss.speed_limited, loss.window_samples);
  EXPECT_EQ(loss.iteration_limited, loss.window_samples);
  EXPECT_EQ(loss.slipping, 0);
  const std::string text = sim::describe(loss);
  EXPECT_NE(text.find("; in the 5 s before it, the torques were at their limits on 100 % of the "
                      "samples (torque_limits), the speed limits changed the torques on 100 % of "
                      "the samples (controller.max_speed_mps, max_angular_speed_radps), the "
                      "optimiser stopped at its iteration limit on 100 % of the samples "
                      "(controller.max_iterations)"),
            std::string::npos)
      << text;
}

// A run recorded elsewhere gets the closed loop's metrics and loss from its samples alone.
TEST(ClosedLoop, ARecordedRunGetsTheClosedLoopsMetricsAndLoss) {
  const trajectory::Line line;
  Reverser reverser;
  const sim::ClosedLoopSettings settings = limited_line_settings();
  const sim::RunResult r = sim::run_closed_loop(settings, line, reverser);
  // The samples as a log has them: no errors, and past the loss the run went on.
  std::vector<sim::SampleRecord> log = r.samples;
  for (sim::SampleRecord& s : log) s.error = Pose::Zero();
  for (int k = 1; k <= 5; ++k) {
    sim::SampleRecord more = log.back();
    more.t_s += settings.sample_time_s;
    log.push_back(more);
  }
  const sim::Metrics m = sim::metrics_of_record(log, settings, settings.robot.limits);
  ASSERT_EQ(log.size(), r.samples.size());  // cut at the loss
  EXPECT_EQ(m.samples, r.metrics.samples);
  EXPECT_EQ(m.mse, r.metrics.mse);
  EXPECT_EQ(m.control_effort, r.metrics.control_effort);
  ASSERT_TRUE(m.lost.has_value());
  EXPECT_EQ(sim::describe(*m.lost), sim::describe(*r.metrics.lost));
  // A run that stays within the bound is not lost, keeps every sample and has the metrics after
  // the transient.
  sim::ClosedLoopSettings relaxed = settings;
  relaxed.lost_position_error_m = std::numeric_limits<double>::infinity();
  const sim::RunResult run = sim::run_closed_loop(relaxed, line, reverser);
  std::vector<sim::SampleRecord> whole = run.samples;
  const sim::Metrics w = sim::metrics_of_record(whole, relaxed, settings.robot.limits);
  EXPECT_FALSE(w.lost.has_value());
  EXPECT_EQ(whole.size(), run.samples.size());
  ASSERT_TRUE(w.rms_after_transient.allFinite());
  EXPECT_EQ(w.rms_after_transient, run.metrics.rms_after_transient);
  EXPECT_EQ(w.max_abs_error_after_transient, run.metrics.max_abs_error_after_transient);
}

TEST(ClosedLoop, ARunStopsWhereTheEstimateStopsBeingFinite) {
  const trajectory::Line line;
  Idle idle(4);
  const sim::RunResult r = sim::run_closed_loop(line_settings(), line, idle);
  ASSERT_TRUE(r.metrics.lost.has_value());
  EXPECT_EQ(r.metrics.lost->reason, sim::LossReason::NonFiniteEstimate);
  EXPECT_DOUBLE_EQ(r.metrics.lost->t_s, 2.0);
  EXPECT_EQ(r.samples.size(), 5U);
  EXPECT_EQ(sim::to_string(r.metrics.lost->reason), "non_finite_estimate");
}

// Each controller on the exact model (no disturbance), from 0.5 m and 45 degrees off the
// lemniscate, with limits the start would break by far.
struct Case {
  const char* name;
  std::function<std::unique_ptr<control::Controller>(const control::MotionLimits&)> make;
};

// On the exact model every sample keeps to the limits to rounding, or, through the identifier,
// to its velocity estimate's error (under the 1 mm/s of a reversal's dead band). With the paper's
// disturbance (0.01 sin(2t) on both accelerations, unknown to the controllers) to what it adds
// before the estimate catches it: 0.005 m/s a sample, 0.01 m/s allowed.
void check_speed_limits(bool disturbed);

TEST(ClosedLoop, EveryControllerKeepsToTheSpeedLimits) { check_speed_limits(false); }
TEST(ClosedLoop, EveryControllerKeepsToTheSpeedLimitsUnderTheDisturbance) {
  check_speed_limits(true);
}

void check_speed_limits(bool disturbed) {
  sim::Scenario scenario = sim::paper_lemniscate();
  if (!disturbed) scenario.robot.disturbance = plant::Disturbance{};
  const double exact_slack = disturbed ? 0.01 : 1e-9;
  scenario.initial_pose = Pose(0.75 - 0.5 * std::cos(1.212), -0.5 * std::sin(1.212), 1.212 + 0.785);
  scenario.duration_s = 25.0;
  const auto reference = sim::make_trajectory(scenario.trajectory);
  const double ts = scenario.sample_time_s;
  const plant::Parameters robot = scenario.robot.parameters;
  control::NominalPredictor predictor({robot, ts, 2});
  static const ident::IdentifierModel model = anpc_test::trained_identifier();
  ident::PostureIdentifier identifier(model);
  control::ModelInverseFeedforward ff(robot, ts);
  // The recipe's weights without its speed weight (the limits alone are under test).
  const auto context = [&](const control::MotionLimits& m) {
    return control::ControlContext::make(ts, {}, m, robot);
  };
  const auto predictive = [&](const control::MotionLimits& m, control::Predictor& through) {
    control::PredictiveSettings s;  // the tuned preset's
    s.q_v = 0.0;
    return std::make_unique<control::PredictiveController>(context(m), s, through, ff);
  };
  const auto linear_mpc = [&](control::LinearMpcSettings s, const control::MotionLimits& m) {
    return std::make_unique<control::LinearMpc>(context(m), s);
  };
  const std::vector<Case> cases{
      {"anpc", [&](const control::MotionLimits& m) { return predictive(m, predictor); }},
      {"anpc, neural identifier",
       [&](const control::MotionLimits& m) { return predictive(m, identifier); }},
      {"kanayama",
       [&](const control::MotionLimits& m) {
         return std::make_unique<control::Kanayama>(context(m));
       }},
      {"linear-mpc",
       [&](const control::MotionLimits& m) { return linear_mpc(control::LinearMpcSettings{}, m); }},
      {"linear-mpc kinematic", [&](const control::MotionLimits& m) {
         return linear_mpc(control::LinearMpcSettings::kinematic(), m);
       }}};
  control::MotionLimits limits;
  limits.max_speed_mps = 0.35;
  limits.max_reverse_speed_mps = 0.02;
  limits.max_angular_speed_radps = 0.6;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const bool learned = std::string(c.name).find("neural") != std::string::npos;
    const double slack = exact_slack + (learned ? 1e-3 : 0.0);
    // Unlimited, the start breaks the limits (so that the test has something to hold)...
    auto free = c.make(control::MotionLimits::none());
    const sim::RunResult unlimited =
        sim::run_closed_loop(sim::closed_loop_settings(scenario, *reference), *reference, *free);
    double worst = 0.0;
    for (const auto& rec : unlimited.samples) {
      worst = std::max({worst, rec.state.v_mps / limits.max_speed_mps,
                        -rec.state.v_mps / limits.max_reverse_speed_mps,
                        std::abs(rec.state.omega_radps) / limits.max_angular_speed_radps});
    }
    EXPECT_GT(worst, 1.05);
    // ... and with the limits, every sample keeps to them on the plant.
    auto limited = c.make(limits);
    const sim::RunResult r =
        sim::run_closed_loop(sim::closed_loop_settings(scenario, *reference), *reference, *limited);
    ASSERT_FALSE(r.metrics.lost.has_value()) << sim::describe(*r.metrics.lost);
    for (const auto& rec : r.samples) {
      ASSERT_LE(rec.state.v_mps, limits.max_speed_mps + slack) << "t " << rec.t_s;
      ASSERT_GE(rec.state.v_mps, -limits.max_reverse_speed_mps - slack) << "t " << rec.t_s;
      ASSERT_LE(std::abs(rec.state.omega_radps), limits.max_angular_speed_radps + slack)
          << "t " << rec.t_s;
    }
    EXPECT_GT(r.metrics.motion_limited_samples, 0);
  }
}

}  // namespace
