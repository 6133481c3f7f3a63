// The real-time iteration (control::RealTimeIteration) against its definition: on a
// linear-quadratic problem, where one Gauss-Newton step is the minimum, one step per sample
// equals the converged Gauss-Newton step; the split API (prepare() between samples, then
// feedback()) equals the one-call step() bit for bit; and in closed loop on the paper's cases it
// stays close to the converged step (docs/performance.md has the figures).
#include <gtest/gtest.h>

#include <cmath>
#include <span>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <vector>

#include "anpc/control/predictive_controller.hpp"
#include "anpc/control/real_time_iteration.hpp"
#include "anpc/plant/robot.hpp"
#include "anpc/recipe/controller_spec.hpp"
#include "anpc/recipe/run.hpp"
#include "anpc/sim/scenario.hpp"
#include "anpc/trajectory/trajectory.hpp"
#include "anpc_test/eigen_assert.hpp"
#include "predictive_support.hpp"

namespace {
using anpc::Pose;
using anpc::Status;
using anpc::Torques;
using namespace anpc::control;
namespace plant = anpc::plant;
namespace recipe = anpc::recipe;
namespace sim = anpc::sim;
namespace trajectory = anpc::trajectory;

// z = (x, y, theta, vx, vy, omega): a point that each torque pair accelerates, linear in z and
// tau, so that every pose residual is linear in the corrections and in the present state.
class LinearPredictor final : public Predictor {
 public:
  static constexpr int kSize = 6;
  explicit LinearPredictor(double ts) : ts_(ts) {
    a_.setIdentity(kSize, kSize);
    a_.topRightCorner<3, 3>().diagonal().setConstant(ts);
    b_.setZero(kSize, 2);
    b_.row(0) << 0.3, 0.2;
    b_.row(1) << -0.1, 0.4;
    b_.row(2) << 1.0, -1.0;
    b_.bottomRows<3>() = b_.topRows<3>() / ts;
  }
  int state_size() const override { return kSize; }
  void reset(const Pose& initial) override {
    state_.setZero(kSize);
    state_.head<3>() = initial;
  }
  void observe(const Pose& measured, const Torques& last_applied) noexcept override {
    Eigen::VectorXd next(kSize);
    step(state_, last_applied, next, nullptr, nullptr);
    if (measured.allFinite()) next.head<3>() = measured;
    state_ = next;
  }
  void current_state(Eigen::Ref<Eigen::VectorXd> z) const noexcept override { z = state_; }
  void step(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
            Eigen::Ref<Eigen::VectorXd> z_next, Eigen::MatrixXd* d_next_d_state,
            Eigen::MatrixXd* d_next_d_tau) const noexcept override {
    z_next.noalias() = a_ * z + b_ * tau;
    if (d_next_d_state != nullptr) *d_next_d_state = a_;
    if (d_next_d_tau != nullptr) *d_next_d_tau = b_;
  }
  void step_sensitivity(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                        Eigen::Ref<Eigen::VectorXd> z_next,
                        const Eigen::Ref<const Eigen::MatrixXd>& d_state_d_u,
                        Eigen::Ref<Eigen::MatrixXd> d_next_d_u,
                        Eigen::MatrixXd* d_next_d_tau) const noexcept override {
    step(z, tau, z_next, nullptr, d_next_d_tau);
    d_next_d_u.noalias() = a_ * d_state_d_u;
  }

 private:
  double ts_;
  Eigen::MatrixXd a_, b_;
  Eigen::VectorXd state_ = Eigen::VectorXd::Zero(kSize);
};

// The linear-quadratic problem: pose, effort and rate rows only (the speed and limit rows are
// nonlinear in the poses), no torque limits, the exact minimum of each step.
PredictiveSettings linear_quadratic(Optimizer optimizer) {
  PredictiveSettings s;
  s.horizon = 5;
  s.tail_steps = 2;
  s.q = 100.0;
  s.q_theta = 1.0;
  s.r = 0.1;
  s.r_rate = 1.0;
  s.q_v = 0.0;
  s.motion_limit_weight = 0.0;
  s.optimizer = optimizer;
  s.max_iterations = 50;
  s.tolerance = 0.0;
  return s;
}
// Its loop: no speed limits, torque limits far beyond what it asks for.
ControlContext linear_quadratic_context() {
  return ControlContext::make(0.5, {1e3, 1e3}, MotionLimits::none(), plant::Parameters{});
}

// Runs `samples` samples of the lemniscate through a linear plant (the predictor's own model,
// with the measurement off by `offset` so that the prepared prediction is not the measured
// state) and returns the corrections of each sample. With `split`, prepare() runs after each
// sample for the next one and feedback() takes the measurement; else step() does both.
// (`c` is a PredictiveController, or with `split` a RealTimeIteration.)
template <typename C>
std::vector<ControlOutput> run(C& c, LinearPredictor& plant_model, int samples, bool split,
                               const Pose& offset = {0.01, -0.02, 0.05}) {
  const double ts = c.context().sample_time_s;
  const trajectory::Lemniscate reference;
  const Pose start = trajectory::Lemniscate::paper_initial_pose();
  plant_model.reset(start);
  c.reset(start);
  std::vector<Pose> window(static_cast<std::size_t>(c.horizon()) + 1);
  ControlInput input;
  input.reference = window;
  std::vector<ControlOutput> outputs;
  Eigen::VectorXd z(LinearPredictor::kSize), next(LinearPredictor::kSize);
  plant_model.current_state(z);
  for (int k = 0; k < samples; ++k) {
    reference.sample_window(k, ts, window);
    input.t_s = k * ts;
    input.measured_pose = z.head<3>() + (k % 2 == 0 ? offset : Pose(-offset));
    ControlOutput out;
    Status status = Status::Ok;
    if constexpr (std::is_same_v<C, RealTimeIteration>) {
      if (split && k > 0) {
        EXPECT_EQ(c.prepare(input), Status::Ok);  // before the measurement (not read)
      }
      status = split ? c.feedback(input, out) : c.step(input, out);
    } else {
      status = c.step(input, out);
    }
    EXPECT_EQ(status, Status::Ok) << "k " << k;
    outputs.push_back(out);
    plant_model.step(z, out.tau, next, nullptr, nullptr);
    z = next;
    input.last_applied = out.tau;
  }
  return outputs;
}

TEST(RealTimeIteration, NamedRti) {
  EXPECT_EQ(to_string(Optimizer::RealTimeIteration), "rti");
  EXPECT_EQ(optimizer_from_string("rti"), Optimizer::RealTimeIteration);
}

TEST(RealTimeIteration, RunsTheRealTimeIterationOnly) {
  LinearPredictor model(0.5);
  ZeroFeedforward ff;
  EXPECT_THROW(RealTimeIteration(linear_quadratic_context(),
                                 linear_quadratic(Optimizer::GaussNewton), model, ff),
               std::invalid_argument);
  EXPECT_THROW(PredictiveController(linear_quadratic_context(),
                                    linear_quadratic(Optimizer::RealTimeIteration), model, ff),
               std::invalid_argument);
}

TEST(RealTimeIteration, OneStepIsTheConvergedStepOnALinearQuadraticProblem) {
  LinearPredictor model_rti(0.5), model_gn(0.5), plant_rti(0.5), plant_gn(0.5);
  ZeroFeedforward ff_rti, ff_gn;
  RealTimeIteration rti(linear_quadratic_context(), linear_quadratic(Optimizer::RealTimeIteration),
                        model_rti, ff_rti);
  PredictiveController gn(linear_quadratic_context(), linear_quadratic(Optimizer::GaussNewton),
                          model_gn, ff_gn);
  const auto a = run(rti, plant_rti, 30, false);
  const auto b = run(gn, plant_gn, 30, false);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 1; k < a.size(); ++k) {
    SCOPED_TRACE(::testing::Message() << "k " << k);
    EXPECT_EQ(a[k].iterations, 1);
    // The same minimum up to the Levenberg-Marquardt damping of J^T J (1e-6 relative, below 1e-9
    // in Gauss-Newton's later iterations), whose differences the closed loop carries on.
    EXPECT_MATRIX_NEAR(a[k].tau_feedback, b[k].tau_feedback,
                       1e-5 * b[k].tau_feedback.norm() + 1e-9);
    EXPECT_NEAR(a[k].cost, b[k].cost, 1e-5 * b[k].cost);
  }
  EXPECT_GT(b.back().tau_feedback.norm(), 1e-4);  // not a comparison of zeros
}

TEST(RealTimeIteration, PrepareThenFeedbackIsTheOneCallStepBitForBit) {
  // Through the neural identifier adapting online and its neural feedforward, the nonlinear case.
  const sim::Scenario scenario = sim::paper_lemniscate();
  recipe::ControllerSpec spec = recipe::tuned_controller();
  spec.anpc.optimizer = Optimizer::RealTimeIteration;
  spec.adaptation.enabled = true;
  spec.adapt_feedforward = true;
  spec.apply_scenario(scenario);
  const recipe::TrainedModels models = recipe::train_models(scenario, spec);
  std::vector<std::vector<std::pair<Torques, double>>> runs;  // torques and cost of each sample
  for (const bool split : {false, true}) {
    recipe::ControllerBundle bundle = recipe::build_controller(spec, models);
    auto& c = dynamic_cast<RealTimeIteration&>(*bundle.controller);
    plant::Robot robot(scenario.robot);
    const trajectory::Lemniscate reference;
    const Pose start = trajectory::Lemniscate::paper_initial_pose();
    robot.reset({start.x(), start.y(), start.z(), 0.0, 0.0});
    c.reset(start);
    std::vector<Pose> window(static_cast<std::size_t>(c.horizon()) + 1);
    ControlInput input;
    input.reference = window;
    std::vector<std::pair<Torques, double>> r;
    for (int k = 0; k <= 100; ++k) {
      reference.sample_window(k, scenario.sample_time_s, window);
      input.t_s = k * scenario.sample_time_s;
      if (split) {
        EXPECT_EQ(c.prepare(input), Status::Ok);
      }
      input.measured_pose = robot.state().pose();
      ControlOutput out;
      EXPECT_EQ(split ? c.feedback(input, out) : c.step(input, out), Status::Ok);
      r.emplace_back(out.tau, out.cost);
      input.last_applied = robot.step(out.tau, scenario.sample_time_s);
    }
    runs.push_back(r);
  }
  for (std::size_t k = 0; k < runs[0].size(); ++k) {
    ASSERT_EQ(runs[0][k].first, runs[1][k].first) << "k " << k;
    ASSERT_EQ(runs[0][k].second, runs[1][k].second) << "k " << k;
  }
}

TEST(RealTimeIteration, AnotherWindowInFeedbackPreparesAgain) {
  LinearPredictor model_a(0.5), model_b(0.5), plant_a(0.5), plant_b(0.5);
  ZeroFeedforward ff_a, ff_b;
  RealTimeIteration a(linear_quadratic_context(), linear_quadratic(Optimizer::RealTimeIteration),
                      model_a, ff_a);
  RealTimeIteration b(linear_quadratic_context(), linear_quadratic(Optimizer::RealTimeIteration),
                      model_b, ff_b);
  (void)run(a, plant_a, 10, false);
  (void)run(b, plant_b, 10, false);
  // b prepares for a window that does not come: its feedback must prepare for the one that does.
  std::vector<Pose> window(static_cast<std::size_t>(a.horizon()) + 1, Pose(1.0, 2.0, 0.5));
  std::vector<Pose> other(window.size(), Pose(1.1, 2.0, 0.5));
  ControlInput input;
  input.t_s = 5.0;
  input.reference = other;
  EXPECT_EQ(b.prepare(input), Status::Ok);
  input.reference = window;
  input.measured_pose = Pose(1.0, 1.9, 0.4);
  ControlOutput out_a, out_b;
  EXPECT_EQ(a.step(input, out_a), Status::Ok);
  EXPECT_EQ(b.feedback(input, out_b), Status::Ok);
  EXPECT_EQ(out_a.tau, out_b.tau);
}

TEST(RealTimeIteration, AnUnusableWindowPreparesNothing) {
  LinearPredictor model(0.5);
  ZeroFeedforward ff;
  RealTimeIteration c(linear_quadratic_context(), linear_quadratic(Optimizer::RealTimeIteration),
                      model, ff);
  c.reset(Pose::Zero());
  std::vector<Pose> window(static_cast<std::size_t>(c.horizon()) + 1, Pose::Zero());
  ControlInput input;
  input.reference = std::span<const Pose>(window).first(2);
  EXPECT_EQ(c.prepare(input), Status::InvalidInput);
  window.back().x() = std::nan("");
  input.reference = window;
  EXPECT_EQ(c.prepare(input), Status::InvalidInput);
  ControlOutput out;
  EXPECT_EQ(c.feedback(input, out), Status::InvalidInput);
  EXPECT_TRUE(out.tau.allFinite());
}

// ---- Closed loop on the paper's cases -------------------------------------------------------

// The position RMS after the transient, rti against converged Gauss-Newton, with `anpc track`'s
// controller (the neural identifier and feedforward) on the paper's four cases. Measured
// (docs/performance.md): within 1 % at N = 5, 12.5 % above on the lemniscate at N = 1 and 5 %
// below on the square at N = 1; the tolerance is 15 %, and no reversal is added. Both on the same
// cost: rti keeps the speed weights in full after the start, so the converged step does here.
TEST(RealTimeIteration, ClosedLoopStaysNearTheConvergedStepOnThePapersCases) {
  for (const sim::Scenario& scenario : {sim::paper_lemniscate(), sim::paper_square()}) {
    recipe::TrainedModels models;
    for (const int horizon : {1, 5}) {
      SCOPED_TRACE(::testing::Message() << scenario.name << " N " << horizon);
      std::vector<recipe::Run> runs;
      for (const Optimizer o : {Optimizer::GaussNewton, Optimizer::RealTimeIteration}) {
        recipe::ControllerSpec spec = recipe::tuned_controller();
        spec.anpc.horizon = horizon;
        spec.anpc.optimizer = o;
        spec.anpc.speed_weight_after_start = 1.0;
        runs.push_back(recipe::run(scenario, spec, models));
        models = runs.back().models;
      }
      const auto& converged = runs[0].run.metrics;
      const auto& rti = runs[1].run.metrics;
      ASSERT_FALSE(rti.lost.has_value());
      const double rms_converged = converged.rms_after_transient.head<2>().norm();
      const double rms_rti = rti.rms_after_transient.head<2>().norm();
      std::cout << scenario.name << " N " << horizon << ": position RMS after the transient "
                << rms_rti << " m (rti), " << rms_converged << " m (converged)\n";
      EXPECT_LT(rms_rti, 1.15 * rms_converged);
      EXPECT_LE(rti.velocity_reversals_whole_run, converged.velocity_reversals_whole_run);
      EXPECT_EQ(rti.status_counts[static_cast<std::size_t>(Status::NonFinite)], 0);
      EXPECT_EQ(rti.status_counts[static_cast<std::size_t>(Status::MaxIterations)], 0);
    }
  }
}

}  // namespace
