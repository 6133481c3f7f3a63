// The predictive controller's steps against their definitions: the Gauss-Newton residual
// Jacobian and the exact horizon gradient against finite differences, the paper's gradient
// (eqs. 55-58) and its one-step Jacobians (eqs. 69-74, computed here by hand from the network's
// weights), the warm start and the apply rule; then the closed loop on the lemniscate with the
// nominal model.
#include "anpc/control/predictive_controller.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <vector>

#include "../ident/test_models.hpp"
#include "anpc/plant/robot.hpp"
#include "anpc/sim/closed_loop.hpp"
#include "anpc/sim/scenario.hpp"
#include "anpc/trajectory/trajectory.hpp"
#include "anpc_test/eigen_assert.hpp"
#include "anpc_test/finite_difference.hpp"
#include "predictive_support.hpp"
#include "probe_solver.hpp"

namespace {
using anpc::PlantState;
using anpc::Pose;
using anpc::Status;
using anpc::Torques;
using anpc::wrap_angle;
using namespace anpc::control;
using Probed = anpc_test::ProbedController;
namespace ident = anpc::ident;
namespace plant = anpc::plant;
namespace sim = anpc::sim;
namespace trajectory = anpc::trajectory;

constexpr double kPi = std::numbers::pi;

// The loop at `ts` on the paper's robot, with `motion` and `limits`.
ControlContext at(double ts = 0.5, const MotionLimits& motion = {},
                  const plant::TorqueLimits& limits = {}) {
  return ControlContext::make(ts, limits, motion, plant::Parameters{});
}

// The tuned weights at N and a tail, per prediction step, without the speed weight.
PredictiveSettings settings_with(int horizon, int tail, double r_rate = 1.0) {
  PredictiveSettings s;
  s.horizon = horizon;
  s.tail_steps = tail;
  s.weight_step_s = 0.0;
  s.q = 100.0;
  s.q_theta = 1.0;
  s.r = 0.1;
  s.r_rate = r_rate;
  s.q_v = 0.0;
  return s;
}

// The controller mid-run: the robot was at `start` on the lemniscate (off the reference), moved
// one sample under `first` torques, and the controller is prepared at the pose it reached, so that
// the predictor's state holds non-zero velocities (and, for the network, a non-zero context).
struct MidRun {
  trajectory::Lemniscate reference;
  std::vector<Pose> window;
  ControlInput input;
  Pose start;

  MidRun(Probed& c, double t_s, const Pose& offset, const Torques& first,
         double heading_turns = 0.0, bool step_last = false)
      : reference(trajectory::Lemniscate::Settings{}),
        window(static_cast<std::size_t>(c.horizon()) + 1) {
    const double ts = c.context().sample_time_s;
    start = reference.pose(t_s) + offset;
    start.z() += 2.0 * kPi * heading_turns;
    plant::Robot robot{plant::Robot::Settings{}};
    robot.reset({start.x(), start.y(), start.z(), 0.2, 0.3});
    c.reset(start);
    reference.sample(t_s - ts, ts, window);
    input.t_s = t_s - ts;
    input.measured_pose = start;
    input.reference = window;
    c.set_up(input);
    const Torques applied = robot.step(first, ts);
    reference.sample(t_s, ts, window);
    input.t_s = t_s;
    input.measured_pose = robot.state().pose();
    input.last_applied = applied;
    if (step_last) {
      ControlOutput out;
      c.step(input, out);
    } else {
      c.set_up(input);
    }
  }
};

Eigen::VectorXd random_corrections(int horizon, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd c(2 * horizon);
  for (int i = 0; i < horizon; ++i) {
    const double sum = 0.01 * u(rng), difference = 0.1 * u(rng);
    c[2 * i] = 0.5 * (sum - difference);
    c[2 * i + 1] = 0.5 * (sum + difference);
  }
  return c;
}

// Checks residual_jacobian() and gradient() at u against central differences of
// residuals() and of the cost.
void check_horizon_derivatives(HorizonProblem& problem, const Eigen::VectorXd& u) {
  problem.evaluate(u, HorizonProblem::Derivatives::Full);
  const Eigen::MatrixXd jacobian = problem.residual_jacobian();
  Eigen::VectorXd gradient(u.size());
  problem.gradient(gradient);
  EXPECT_TRUE(anpc_test::check_jacobian(
      [&](const Eigen::VectorXd& v) {
        problem.evaluate(v, HorizonProblem::Derivatives::None);
        return Eigen::VectorXd(problem.residuals());
      },
      u, jacobian, 1e-6, 1e-9));
  const Eigen::VectorXd numeric = anpc_test::central_difference_gradient(
      [&](const Eigen::VectorXd& v) {
        return problem.evaluate(v, HorizonProblem::Derivatives::None);
      },
      u);
  EXPECT_TRUE(anpc_test::derivative_matches(gradient, numeric, 1e-6, 1e-9));
  EXPECT_GT(gradient.norm(), 1e-3);  // not a check of zeros
  // The same gradient by the backward pass, after a prediction without derivatives.
  problem.evaluate(u, HorizonProblem::Derivatives::None);
  Eigen::VectorXd adjoint(u.size());
  ASSERT_TRUE(problem.adjoint_gradient(u, adjoint));
  EXPECT_MATRIX_NEAR(adjoint, gradient, 1e-12 * gradient.norm());
}

TEST(PredictiveController, ResidualJacobianAndHorizonGradientMatchFiniteDifferences) {
  std::mt19937 rng(21);
  plant::Parameters heavy;
  heavy.mass_kg = 0.9;
  for (const int horizon : {1, 3, 5})
    for (const int tail : {0, 2})
      for (const bool model_inverse : {false, true}) {
        SCOPED_TRACE(::testing::Message() << "N " << horizon << " tail " << tail
                                          << (model_inverse ? " model-inverse" : " zero"));
        NominalPredictor predictor = anpc_test::nominal_predictor();
        ZeroFeedforward zero;
        ModelInverseFeedforward inverse(heavy, 0.5);
        Feedforward& ff = model_inverse ? static_cast<Feedforward&>(inverse) : zero;
        Probed c(at(), settings_with(horizon, tail), predictor, ff);
        MidRun run(c, 7.0, {0.05, -0.08, 0.3}, {0.01, 0.04});
        for (int trial = 0; trial < 3; ++trial) {
          check_horizon_derivatives(c.problem(), random_corrections(horizon, rng));
        }
      }
}

// The horizon problem on its own, without a controller: set up at a state of the robot's,
// its derivatives match finite differences and its bounds keep tau_ref + u within the limits.
TEST(HorizonProblem, StandsAloneWithoutAController) {
  std::mt19937 rng(27);
  NominalPredictor predictor = anpc_test::nominal_predictor();
  ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
  const ControlContext context = at(0.5, MotionLimits::none(), {0.05, 0.04});
  HorizonProblem problem(context, settings_with(4, 2), predictor);
  EXPECT_EQ(problem.corrections(), 8);
  EXPECT_EQ(problem.steps(), 6);
  EXPECT_EQ(problem.residual_count(), 3 * 6 + 2 * 8);
  const trajectory::Lemniscate reference;
  std::vector<Pose> window(8);
  reference.sample(5.0, 0.5, window);
  ControlInput input;
  input.t_s = 5.0;
  input.reference = window;
  input.last_applied = {0.01, 0.02};
  Eigen::VectorXd present(5);
  present << window[0].x() + 0.03, window[0].y() - 0.02, window[0].z() + 2.0 * kPi + 0.1, 0.2, 0.1;
  problem.set_up(input, present, ff);
  EXPECT_MATRIX_NEAR(problem.present_state(), present, 0.0);
  EXPECT_NEAR(problem.theta_branch(), -2.0 * kPi, 1e-12);
  for (int i = 0; i < 4; ++i) {
    const Torques& ref = problem.reference_torques()[static_cast<std::size_t>(i)];
    EXPECT_DOUBLE_EQ(problem.upper_bounds()[2 * i], 0.05 - ref.x());
    EXPECT_DOUBLE_EQ(problem.lower_bounds()[2 * i + 1], -0.04 - ref.y());
  }
  for (int trial = 0; trial < 3; ++trial) {
    check_horizon_derivatives(problem, random_corrections(4, rng));
  }
}

PredictiveSettings speed_settings(int horizon, int tail);
ControlContext speed_context(double ts = 0.5);

// At a prediction step of m samples (the speeds over Delta, the reference read every m samples)
// the derivatives still match, with the tail, the speed rows and the limit rows.
TEST(PredictiveController, CoarsePredictionStepDerivativesMatchFiniteDifferences) {
  std::mt19937 rng(23);
  for (const int horizon : {1, 2, 5})
    for (const int tail : {0, 2}) {
      SCOPED_TRACE(::testing::Message() << "N " << horizon << " tail " << tail);
      NominalPredictor predictor = anpc_test::nominal_predictor();  // its step: 0.5 s
      ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
      PredictiveSettings s = speed_settings(horizon, tail);
      s.prediction_step_s = 0.5;
      Probed c(speed_context(0.1), s, predictor, ff);
      ASSERT_EQ(c.stride(), 5);
      MidRun run(c, 7.0, {0.05, -0.08, 0.3}, {0.01, 0.04});
      for (int trial = 0; trial < 3; ++trial) {
        check_horizon_derivatives(c.problem(), random_corrections(horizon, rng));
      }
    }
}

// At m samples per prediction step the feedforward applied over the sample is the line through
// the first two steps' torques at the sample's middle; at m = 1 it is the first step's.
TEST(PredictiveController, TheFeedforwardOfASampleIsAtItsMiddleWithinTheStep) {
  for (const int m : {1, 5}) {
    SCOPED_TRACE(::testing::Message() << "m " << m);
    NominalPredictor predictor = anpc_test::nominal_predictor();  // its step: 0.5 s
    ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
    PredictiveSettings s = settings_with(3, 1);
    s.prediction_step_s = 0.5;
    Probed c(at(0.5 / m), s, predictor, ff);
    MidRun run(c, 7.0, {0.01, -0.02, 0.1}, {0.01, 0.04}, 0.0, true);
    ControlOutput out;
    const Status status = c.step(run.input, out);
    ASSERT_TRUE(status == Status::Ok || status == Status::MaxIterations) << to_string(status);
    const std::vector<Torques>& tau_ref = c.problem().reference_torques();
    const Torques expected = tau_ref[0] - 0.5 * (1.0 - 1.0 / m) * (tau_ref[1] - tau_ref[0]);
    EXPECT_GT((tau_ref[1] - tau_ref[0]).norm(), 1e-4);  // a feedforward that changes
    EXPECT_MATRIX_NEAR(out.tau_ref, expected, 1e-15);
  }
}

// The window must reach the last prediction step's reference, m samples per step: one pose
// short is an unusable input, not a read past its end.
TEST(PredictiveController, AWindowShortOfTheCoarseHorizonIsUnusable) {
  NominalPredictor predictor = anpc_test::nominal_predictor();
  ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
  PredictiveSettings s = settings_with(3, 1);
  s.prediction_step_s = 0.5;
  Probed c(at(0.1), s, predictor, ff);
  EXPECT_EQ(c.horizon(), (3 + 1 + 1) * 5);
  const trajectory::Lemniscate reference;
  c.reset(reference.pose(0.0));
  for (const int extra : {0, 1}) {
    std::vector<Pose> window(static_cast<std::size_t>(c.horizon() + extra));
    reference.sample(0.0, 0.1, window);
    ControlInput input;
    input.measured_pose = reference.pose(0.0);
    input.reference = window;
    ControlOutput out;
    const Status status = c.step(input, out);
    EXPECT_EQ(status == Status::InvalidInput, extra == 0) << "extra " << extra;
    EXPECT_TRUE(out.tau.allFinite());
  }
}

TEST(PredictiveController, HorizonDerivativesThroughTheNeuralPredictor) {
  std::mt19937 rng(22);
  for (const auto form : {ident::ModelForm::Increment, ident::ModelForm::Paper}) {
    SCOPED_TRACE(to_string(form));
    ident::PostureIdentifier predictor(
        anpc_test::random_model(form, ident::IncrementCoordinates::Arc, 5, 6));
    ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
    Probed c(at(), settings_with(4, 2, 0.5), predictor, ff);
    MidRun run(c, 12.0, {-0.03, 0.04, -0.2}, {0.02, -0.03});
    for (int trial = 0; trial < 3; ++trial) {
      check_horizon_derivatives(c.problem(), random_corrections(4, rng));
    }
  }
}

// (v, omega) between two poses a prediction step of 0.5 s apart, at the mid-sample heading.
Eigen::Vector2d speed_between(const Pose& from, const Pose& to) {
  const double mid = 0.5 * (from.z() + to.z());
  return {((to.x() - from.x()) * std::cos(mid) + (to.y() - from.y()) * std::sin(mid)) / 0.5,
          (to.z() - from.z()) / 0.5};
}

// The speed and limit rows: q_v, q_omega on each sample's speed error and the penalty beyond
// tight limits (active on some samples, so that both sides of the hinge are checked).
PredictiveSettings speed_settings(int horizon, int tail) {
  PredictiveSettings s = settings_with(horizon, tail);
  s.q_v = 50.0;
  s.q_omega = 3.0;
  s.motion_limit_weight = 40.0;
  return s;
}
// Tight limits for them.
ControlContext speed_context(double ts) {
  MotionLimits m;
  m.max_speed_mps = 0.22;
  m.max_reverse_speed_mps = 0.0;
  m.max_angular_speed_radps = 0.31;
  return at(ts, m);
}

TEST(PredictiveController, SpeedAndLimitRowsMatchFiniteDifferences) {
  std::mt19937 rng(28);
  int active = 0;
  for (const int horizon : {1, 4})
    for (const int tail : {0, 2}) {
      SCOPED_TRACE(::testing::Message() << "N " << horizon << " tail " << tail);
      NominalPredictor predictor = anpc_test::nominal_predictor();
      ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
      Probed c(speed_context(), speed_settings(horizon, tail), predictor, ff);
      MidRun run(c, 7.0, {0.05, -0.08, 0.3}, {0.01, 0.04});
      for (int trial = 0; trial < 3; ++trial) {
        const Eigen::VectorXd u = random_corrections(horizon, rng);
        check_horizon_derivatives(c.problem(), u);
        // Each sample's rows: the pose (3), the speeds (2), the excess over the limits (2).
        c.problem().evaluate(u, HorizonProblem::Derivatives::None);
        const PredictiveSettings& s = c.settings();
        for (int i = 0; i < c.prediction_steps(); ++i) {
          const Pose from = i == 0 ? Pose(run.input.measured_pose) : c.problem().predicted_pose(i);
          const Eigen::Vector2d speed = speed_between(from, c.problem().predicted_pose(i + 1));
          const Eigen::Vector2d ref = speed_between(run.window[static_cast<std::size_t>(i)],
                                                    run.window[static_cast<std::size_t>(i) + 1]);
          const double v = speed[0], omega = speed[1], v_r = ref[0], omega_r = ref[1];
          const auto row = static_cast<Eigen::Index>(7 * i);
          EXPECT_NEAR(c.problem().residuals()[row + 3], std::sqrt(s.q_v) * (v - v_r), 1e-12) << i;
          EXPECT_NEAR(c.problem().residuals()[row + 4], std::sqrt(s.q_omega) * (omega - omega_r),
                      1e-12);
          const double excess_v = std::max({v - 0.22, -v, 0.0});
          const double excess_omega = std::max(std::abs(omega) - 0.31, 0.0);
          EXPECT_NEAR(c.problem().residuals()[row + 5], std::sqrt(40.0) * excess_v, 1e-12) << i;
          EXPECT_NEAR(c.problem().residuals()[row + 6], std::sqrt(40.0) * excess_omega, 1e-12) << i;
          active += (excess_v > 0) + (excess_omega > 0);
        }
      }
    }
  EXPECT_GT(active, 5);  // the hinge was on for some rows
}

// The speed weights over the start and after it: in full until the robot first comes within
// start_radius_m of the reference, then at speed_weight_after_start of themselves.
TEST(PredictiveController, SpeedWeightsDropOnceTheStartIsOver) {
  struct Case {
    Pose offset;
    double start_radius_m;
    double scale;
  };
  // 1.4 cm off: within the default 5 cm after the first step; 9.4 cm off: still in the start;
  // a radius of 0: the start never ends.
  for (const Case& k : {Case{{0.01, -0.01, 0.1}, 0.05, 0.3}, Case{{0.05, -0.08, 0.3}, 0.05, 1.0},
                        Case{{0.01, -0.01, 0.1}, 0.0, 1.0}}) {
    SCOPED_TRACE(::testing::Message()
                 << "offset " << k.offset.transpose() << " radius " << k.start_radius_m);
    PredictiveSettings s = speed_settings(3, 1);
    s.motion_limit_weight = 0.0;
    s.speed_weight_after_start = 0.3;
    s.start_radius_m = k.start_radius_m;
    NominalPredictor predictor = anpc_test::nominal_predictor();
    ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
    Probed c(at(), s, predictor, ff);
    MidRun run(c, 7.0, k.offset, {0.01, 0.04});
    c.problem().evaluate(Eigen::VectorXd::Zero(6), HorizonProblem::Derivatives::None);
    for (int i = 0; i < c.prediction_steps(); ++i) {
      const Pose from = i == 0 ? Pose(run.input.measured_pose) : c.problem().predicted_pose(i);
      const Eigen::Vector2d speed = speed_between(from, c.problem().predicted_pose(i + 1));
      const double v = speed[0], omega = speed[1];
      const Eigen::Vector2d& ref = c.problem().reference_speed()[static_cast<std::size_t>(i)];
      const auto row = static_cast<Eigen::Index>(5 * i);
      EXPECT_NEAR(c.problem().residuals()[row + 3], std::sqrt(k.scale * s.q_v) * (v - ref[0]),
                  1e-12);
      EXPECT_NEAR(c.problem().residuals()[row + 4],
                  std::sqrt(k.scale * s.q_omega) * (omega - ref[1]), 1e-12);
    }
  }
}

// Behind a late pose (the estimator compensating a delay) the weights hold in full after the
// start too; with a current pose they drop.
TEST(PredictiveController, SpeedWeightsHoldInFullBehindALatePose) {
  for (const int delay_samples : {0, 1, 2}) {
    SCOPED_TRACE(::testing::Message() << "delay " << delay_samples);
    PredictiveSettings s = speed_settings(3, 1);
    s.speed_weight_after_start = 0.3;
    s.start_radius_m = 0.05;
    ControlContext context = at();
    if (delay_samples > 0) {
      context.estimator.kind = anpc::estimation::EstimatorKind::Ekf;
      context.estimator.delay_samples = delay_samples;
      context.estimator.pose_std_position_m = 0.001;
      context.estimator.pose_std_heading_rad = 0.002;
    }
    NominalPredictor predictor = anpc_test::nominal_predictor();
    ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
    Probed c(context, s, predictor, ff);
    MidRun run(c, 7.0, {0.01, -0.01, 0.1}, {0.01, 0.04});
    EXPECT_EQ(c.problem().speed_weight_scale(), delay_samples == 0 ? 0.3 : 1.0);
  }
}

TEST(PredictiveController, SpeedRowsThroughTheNeuralPredictor) {
  std::mt19937 rng(29);
  ident::PostureIdentifier predictor(
      anpc_test::random_model(ident::ModelForm::Increment, ident::IncrementCoordinates::Arc, 5, 6));
  ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
  // Every row, and only the rows that are on: the speed error of v alone and the limit on v.
  PredictiveSettings some = speed_settings(3, 1);
  some.q_omega = 0.0;
  ControlContext some_limits = speed_context();
  some_limits.motion.max_angular_speed_radps = std::numeric_limits<double>::infinity();
  const std::pair<ControlContext, PredictiveSettings> cases[] = {
      {speed_context(), speed_settings(3, 1)}, {some_limits, some}};
  for (const auto& [context, s] : cases) {
    Probed c(context, s, predictor, ff);
    MidRun run(c, 12.0, {-0.03, 0.04, -0.2}, {0.02, -0.03});
    EXPECT_EQ(c.problem().residuals().size(),
              (s.q_omega > 0 ? 7 : 5) * c.prediction_steps() + 2 * 2 * s.horizon);
    for (int trial = 0; trial < 3; ++trial)
      check_horizon_derivatives(c.problem(), random_corrections(3, rng));
  }
}

TEST(PredictiveController, OrientationErrorIsMeasuredOnThePresentBranch) {
  // The robot's heading is 2 pi ahead of the reference's: the cost and its derivatives must be
  // those of the wrapped error, continuous in u.
  std::mt19937 rng(23);
  NominalPredictor predictor = anpc_test::nominal_predictor();
  ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
  Probed shifted(at(), settings_with(3, 1), predictor, ff);
  MidRun run(shifted, 9.0, {0.02, 0.01, 0.1}, {0.01, 0.02}, 1.0);
  const Eigen::VectorXd u = random_corrections(3, rng);
  const double cost_shifted = shifted.problem().evaluate(u, HorizonProblem::Derivatives::Full);
  const Eigen::VectorXd residuals_shifted = shifted.problem().residuals();
  check_horizon_derivatives(shifted.problem(), u);

  NominalPredictor predictor2 = anpc_test::nominal_predictor();
  Probed plain(at(), settings_with(3, 1), predictor2, ff);
  MidRun run2(plain, 9.0, {0.02, 0.01, 0.1}, {0.01, 0.02}, 0.0);
  EXPECT_NEAR(plain.problem().evaluate(u, HorizonProblem::Derivatives::None), cost_shifted,
              1e-9 * cost_shifted);
  EXPECT_MATRIX_NEAR(plain.problem().residuals(), residuals_shifted, 1e-9);
}

// Predicts the horizon independently through the predictor and checks predicted_pose,
// one_step_jacobian and paper_gradient against eqs. 55-58 with B_n = dq(t+n+1)/dtau(t+n).
void check_paper_gradient(Probed& c, Predictor& predictor, Feedforward& ff, const MidRun& run,
                          const Eigen::VectorXd& u) {
  const PredictiveSettings& s = c.settings();
  const int n_steps = c.prediction_steps();
  c.problem().evaluate(u, HorizonProblem::Derivatives::Full);
  Eigen::VectorXd gradient(u.size());
  c.problem().paper_gradient(u, gradient);

  std::vector<Torques> tau_ref(static_cast<std::size_t>(n_steps));
  ff.reference_torques(run.input, tau_ref);
  const int nz = predictor.state_size();
  Eigen::VectorXd z(nz), z_next(nz);
  Eigen::MatrixXd b(nz, 2);
  predictor.current_state(z);
  const double present = run.window[0].z() - z[2];
  const double branch = present - wrap_angle(present);
  for (int n = 0; n < s.horizon; ++n) {
    const Torques tau = tau_ref[static_cast<std::size_t>(n)] + u.segment<2>(2 * n);
    predictor.step(z, tau, z_next, nullptr, &b);
    z = z_next;
    const Eigen::Matrix<double, 3, 2> b_pose = b.topRows<3>();
    EXPECT_MATRIX_NEAR(c.problem().one_step_jacobian(n), b_pose, 1e-14);
    EXPECT_MATRIX_NEAR(c.problem().predicted_pose(n + 1), Pose(z.head<3>()), 1e-14);
    Eigen::Vector3d e = run.window[static_cast<std::size_t>(n) + 1] - Pose(z.head<3>());
    e.z() -= branch;
    const Eigen::Vector3d weights(s.q, s.q, s.q_theta);
    const Eigen::Vector2d expected =
        -b_pose.transpose() * weights.asDiagonal() * e + s.r * u.segment<2>(2 * n);
    EXPECT_MATRIX_NEAR(Eigen::Vector2d(gradient.segment<2>(2 * n)), expected,
                       1e-12 * (1.0 + expected.norm()))
        << "n " << n;
  }
}

TEST(PredictiveController, PaperGradientIsEquations55To58WithOneStepJacobians) {
  std::mt19937 rng(24);
  for (const int horizon : {1, 3, 5}) {
    SCOPED_TRACE(::testing::Message() << "N " << horizon);
    NominalPredictor predictor = anpc_test::nominal_predictor();
    ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
    Probed c(at(), settings_with(horizon, 2), predictor, ff);
    MidRun run(c, 31.0, {0.04, 0.03, -0.25}, {0.005, 0.03}, 1.0);
    check_paper_gradient(c, predictor, ff, run, random_corrections(horizon, rng));
  }
}

TEST(PredictiveController, PaperGradientIsExactForOneStepWithoutTailOrRate) {
  // With N = 1, no tail and no rate term, eqs. 55-58 are the whole gradient.
  std::mt19937 rng(25);
  NominalPredictor predictor = anpc_test::nominal_predictor();
  ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
  Probed c(at(), settings_with(1, 0, 0.0), predictor, ff);
  MidRun run(c, 18.0, {0.04, -0.03, 0.2}, {0.01, 0.0});
  const Eigen::VectorXd u = random_corrections(1, rng);
  c.problem().evaluate(u, HorizonProblem::Derivatives::Full);
  Eigen::VectorXd paper(2), exact(2);
  c.problem().paper_gradient(u, paper);
  c.problem().gradient(exact);
  EXPECT_MATRIX_NEAR(paper, exact, 1e-12 * exact.norm());
  // ... and a longer horizon makes them differ (the velocity a torque leaves persists).
  NominalPredictor predictor5 = anpc_test::nominal_predictor();
  Probed c5(at(), settings_with(5, 0, 0.0), predictor5, ff);
  MidRun run5(c5, 18.0, {0.04, -0.03, 0.2}, {0.01, 0.0});
  const Eigen::VectorXd u5 = random_corrections(5, rng);
  c5.problem().evaluate(u5, HorizonProblem::Derivatives::Full);
  Eigen::VectorXd paper5(10), exact5(10);
  c5.problem().paper_gradient(u5, paper5);
  c5.problem().gradient(exact5);
  EXPECT_GT((paper5 - exact5).norm(), 0.1 * exact5.norm());
}

// A paper-form identifier (G = [tau_R, tau_L, x, y, theta] -> q_m(k+1), eq. 66) with random
// weights, no direct connection, and a non-trivial scaling.
ident::IdentifierModel paper_form_model(unsigned seed) {
  auto m = ident::IdentifierModel::untrained(ident::ModelForm::Paper,
                                             ident::IncrementCoordinates::Arc, 6, false, 0.5, seed);
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 0.5);
  std::uniform_real_distribution<double> positive(0.5, 2.0);
  for (Eigen::Index i = 0; i < m.network.parameter_count(); ++i) {
    m.network.mutable_parameters()[i] = normal(rng);
  }
  const double input_scale[5] = {0.05, 0.05, 1.0, 1.0, 2.0};
  for (Eigen::Index i = 0; i < 5; ++i) {
    m.scaling.input_scale[i] = input_scale[i] * positive(rng);
    m.scaling.input_offset[i] = 0.1 * input_scale[i] * normal(rng);
  }
  for (Eigen::Index i = 0; i < 3; ++i) {
    m.scaling.output_scale[i] = positive(rng);
    m.scaling.output_offset[i] = 0.1 * normal(rng);
  }
  return m;
}

TEST(PredictiveController, PaperFormOneStepJacobiansAreEquations69To74) {
  std::mt19937 rng(26);
  const ident::IdentifierModel model = paper_form_model(27);
  ident::PostureIdentifier predictor(model);
  ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
  const int horizon = 4;
  Probed c(at(), settings_with(horizon, 0), predictor, ff);
  MidRun run(c, 14.0, {0.03, -0.05, 0.15}, {0.01, 0.03});
  const Eigen::VectorXd u = random_corrections(horizon, rng);
  c.problem().evaluate(u, HorizonProblem::Derivatives::Full);
  check_paper_gradient(c, predictor, ff, run, u);

  // By hand from the weights: net = VH G~ + VC ctx + Vb (65), h = 2 / (1 + e^-net) - 1 (67),
  // f' = (1 - h^2) / 2 (68), O~ = W h + Wb (11), ctx' = alpha ctx + beta h (12), with
  // G~ = (G - offset_in) / scale_in and q_m = scale_out O~ + offset_out. Then (eqs. 69-74)
  //   d q_m,k / d tau_i = scale_out,k sum_j W_kj f'(net_j) VH_ji / scale_in,i.
  const auto& net = model.network;
  const auto& sc = model.scaling;
  Eigen::VectorXd z(predictor.state_size());
  predictor.current_state(z);
  Pose pose = z.head<3>();
  Eigen::VectorXd context = z.tail(6);
  std::vector<Torques> tau_ref(static_cast<std::size_t>(horizon));
  ff.reference_torques(run.input, tau_ref);
  for (int n = 0; n < horizon; ++n) {
    const Torques tau = tau_ref[static_cast<std::size_t>(n)] + u.segment<2>(2 * n);
    Eigen::VectorXd g(5);
    g << tau.x(), tau.y(), pose.x(), pose.y(), pose.z();
    const Eigen::VectorXd g_scaled = (g - sc.input_offset).cwiseQuotient(sc.input_scale);
    Eigen::VectorXd h(6), f_prime(6);
    for (int j = 0; j < 6; ++j) {
      double a = net.Vb()[j];
      for (int i = 0; i < 5; ++i) a += net.VH()(j, i) * g_scaled[i];
      for (int k = 0; k < 6; ++k) a += net.VC()(j, k) * context[k];
      h[j] = 2.0 / (1.0 + std::exp(-a)) - 1.0;
      f_prime[j] = 0.5 * (1.0 - h[j] * h[j]);
    }
    Eigen::Matrix<double, 3, 2> by_hand;
    Pose next;
    for (int k = 0; k < 3; ++k) {
      double o = net.Wb()[k];
      for (int j = 0; j < 6; ++j) o += net.W()(k, j) * h[j];
      next[k] = sc.output_scale[k] * o + sc.output_offset[k];
      for (int i = 0; i < 2; ++i) {
        double sum = 0.0;
        for (int j = 0; j < 6; ++j) sum += net.W()(k, j) * f_prime[j] * net.VH()(j, i);
        by_hand(k, i) = sc.output_scale[k] * sum / sc.input_scale[i];
      }
    }
    EXPECT_MATRIX_NEAR(c.problem().one_step_jacobian(n), by_hand, 1e-12 * by_hand.norm())
        << "n " << n;
    EXPECT_MATRIX_NEAR(c.problem().predicted_pose(n + 1), next, 1e-12) << "n " << n;
    EXPECT_GT(by_hand.norm(), 1e-3);
    context = net.alpha().cwiseProduct(context) + net.beta().cwiseProduct(h);
    pose = next;
  }
}

TEST(PredictiveController, WarmStartShiftsTheLastSolutionByOneSample) {
  NominalPredictor predictor = anpc_test::nominal_predictor();
  ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
  const int horizon = 4;
  // Without speed limits, so that the applied correction is the plan's first (limit_motion is
  // tested on its own).
  Probed c(at(0.5, MotionLimits::none()), settings_with(horizon, 1), predictor, ff);
  trajectory::Lemniscate reference;
  std::vector<Pose> window(static_cast<std::size_t>(c.horizon()) + 1);
  const Pose start = trajectory::Lemniscate::paper_initial_pose();
  c.reset(start);
  reference.sample(0.0, 0.5, window);
  ControlInput input;
  input.measured_pose = start;
  input.reference = window;
  ControlOutput out;
  ASSERT_NE(c.step(input, out), Status::InvalidInput);
  const Eigen::VectorXd solution = c.corrections();
  EXPECT_GT(solution.norm(), 1e-4);
  EXPECT_MATRIX_NEAR(out.tau_feedback, Torques(solution.head<2>()), 0.0);
  EXPECT_MATRIX_NEAR(out.tau, Torques(out.tau_ref + out.tau_feedback), 1e-15);
  reference.sample(0.5, 0.5, window);
  input.t_s = 0.5;
  input.measured_pose = start + Pose(0.001, 0.002, 0.0);
  input.last_applied = out.tau;
  c.set_up(input);
  Eigen::VectorXd shifted = solution;
  for (int i = 0; i + 1 < horizon; ++i) shifted.segment<2>(2 * i) = solution.segment<2>(2 * i + 2);
  EXPECT_MATRIX_NEAR(c.corrections(), shifted, 0.0);
}

TEST(PredictiveController, LiteralApplyRuleAppliesTheLastCorrection) {
  NominalPredictor predictor = anpc_test::nominal_predictor();
  ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
  PredictiveSettings s = settings_with(3, 0);
  s.apply = ApplyRule::Last;
  // Without speed limits: the applied correction is the plan's, unlimited.
  Probed c(at(0.5, MotionLimits::none()), s, predictor, ff);
  trajectory::Lemniscate reference;
  std::vector<Pose> window(static_cast<std::size_t>(c.horizon()) + 1);
  reference.sample(0.0, 0.5, window);
  c.reset(trajectory::Lemniscate::paper_initial_pose());
  ControlInput input;
  input.measured_pose = trajectory::Lemniscate::paper_initial_pose();
  input.reference = window;
  ControlOutput out;
  c.step(input, out);
  EXPECT_MATRIX_NEAR(out.tau_feedback, Torques(c.corrections().tail<2>()), 0.0);
  EXPECT_GT((c.corrections().tail<2>() - c.corrections().head<2>()).norm(), 1e-6);
}

TEST(PredictiveController, OptimizerNamesReadBackAsTheirOptimizer) {
  for (const Optimizer o : {Optimizer::Paper, Optimizer::Gradient, Optimizer::GaussNewton,
                            Optimizer::GaussNewtonReusedHessian, Optimizer::RealTimeIteration}) {
    EXPECT_EQ(optimizer_from_string(to_string(o)), o) << to_string(o);
  }
  EXPECT_EQ(to_string(Optimizer::GaussNewtonReusedHessian), "gauss-newton-reused-hessian");
  EXPECT_EQ(optimizer_from_string("gauss_newton"), std::nullopt);
  EXPECT_EQ(optimizer_from_string(""), std::nullopt);
}

TEST(PredictiveController, GaussNewtonConvergesToAStationaryPointWithoutLimits) {
  Eigen::VectorXd exact;
  // With a new J^T J at every iteration, and with one reused while it converges fast (its
  // gradients by the adjoint): the same stationary point.
  for (const Optimizer o : {Optimizer::GaussNewton, Optimizer::GaussNewtonReusedHessian}) {
    SCOPED_TRACE(to_string(o));
    NominalPredictor predictor = anpc_test::nominal_predictor();
    ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
    PredictiveSettings s = settings_with(5, 2);
    s.max_iterations = 50;
    s.tolerance = 0.0;
    s.optimizer = o;
    Probed c(at(), s, predictor, ff);
    MidRun run(c, 21.0, {0.05, -0.05, 0.3}, {0.01, 0.03}, 0.0, true);
    const Eigen::VectorXd u = c.corrections();
    const double initial = c.diagnostics().initial_cost;
    Eigen::VectorXd gradient(u.size()), at_zero(u.size());
    c.problem().evaluate(u, HorizonProblem::Derivatives::Full);
    c.problem().gradient(gradient);
    c.problem().evaluate(Eigen::VectorXd::Zero(u.size()), HorizonProblem::Derivatives::Full);
    c.problem().gradient(at_zero);
    EXPECT_LT(c.diagnostics().final_cost, 0.5 * initial);
    EXPECT_LT(gradient.norm(), 1e-6 * at_zero.norm())
        << "gradient " << gradient.transpose() << " at zero " << at_zero.transpose();
    if (o == Optimizer::GaussNewtonReusedHessian) {
      EXPECT_MATRIX_NEAR(u, exact, 1e-6 * exact.norm());
    } else {
      exact = u;
    }
  }
}

// The part of the gradient a box [lower, upper] lets a descent follow: all of it inside, only
// the inward part at a bound (zero at a first-order point of the box).
Eigen::VectorXd projected_gradient(const Eigen::VectorXd& u, const Eigen::VectorXd& g,
                                   const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) {
  Eigen::VectorXd p = g;
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    if (u[i] <= lower[i]) p[i] = std::min(g[i], 0.0);
    if (u[i] >= upper[i]) p[i] = std::max(g[i], 0.0);
  }
  return p;
}

// With torque limits that bind, Gauss-Newton holds the corrections its gradient pushes beyond
// a bound and takes the Newton step over the rest, with more damping where the projected step
// climbs: within its 100 iterations it ends below the cost of 5000 projected gradient
// iterations, with most of the projected gradient gone.
TEST(PredictiveController, GaussNewtonDescendsAlongTheBoundsWhereTorqueLimitsBind) {
  double gradient_cost = 0.0;
  for (const Optimizer o :
       {Optimizer::Gradient, Optimizer::GaussNewton, Optimizer::GaussNewtonReusedHessian}) {
    SCOPED_TRACE(to_string(o));
    NominalPredictor predictor = anpc_test::nominal_predictor();
    ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
    PredictiveSettings s = settings_with(5, 2);
    s.max_iterations = o == Optimizer::Gradient ? 5000 : 100;
    s.tolerance = 0.0;
    s.optimizer = o;
    Probed c(at(0.5, {}, {0.02, 0.02}), s, predictor, ff);
    // 0.3 m off the path and turned away from it: the plan wants more torque than the limits.
    MidRun run(c, 21.0, {0.3, -0.3, 0.8}, {0.02, -0.02}, 0.0, true);
    const Eigen::VectorXd u = c.corrections();
    const Eigen::VectorXd& lower = c.problem().lower_bounds();
    const Eigen::VectorXd& upper = c.problem().upper_bounds();
    Eigen::VectorXd gradient(u.size()), at_zero(u.size());
    const double cost = c.problem().evaluate(u, HorizonProblem::Derivatives::Full);
    c.problem().gradient(gradient);
    if (o == Optimizer::Gradient) {
      gradient_cost = cost;
      continue;
    }
    Eigen::VectorXd zero = Eigen::VectorXd::Zero(u.size());
    c.problem().evaluate(zero, HorizonProblem::Derivatives::Full);
    c.problem().gradient(at_zero);
    int bound = 0;
    for (Eigen::Index i = 0; i < u.size(); ++i) {
      ASSERT_GE(u[i], lower[i]);
      ASSERT_LE(u[i], upper[i]);
      bound += u[i] == lower[i] || u[i] == upper[i];
    }
    EXPECT_GT(bound, 0) << "the limits must bind for this test to mean anything";
    EXPECT_LT(cost, gradient_cost);
    EXPECT_LT(projected_gradient(u, gradient, lower, upper).norm(),
              0.05 * projected_gradient(zero, at_zero, lower, upper).norm());
  }
}

TEST(PredictiveController, RejectsBadSettings) {
  NominalPredictor predictor = anpc_test::nominal_predictor();
  ZeroFeedforward ff;
  const auto rejects = [&](auto edit, const char* what) {
    PredictiveSettings s;
    edit(s);
    try {
      PredictiveController c(at(), s, predictor, ff);
      ADD_FAILURE() << "accepted " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  rejects([](PredictiveSettings& s) { s.horizon = 0; }, "horizon");
  rejects([](PredictiveSettings& s) { s.tail_steps = -1; }, "tail_steps");
  rejects([](PredictiveSettings& s) { s.q = -1.0; }, "q must");
  rejects([](PredictiveSettings& s) { s.r = std::nan(""); }, "r must");
  rejects([](PredictiveSettings& s) { s.r_rate = -1.0; }, "r_rate");
  rejects(
      [](PredictiveSettings& s) {
        s.q = 0.0;
        s.q_theta = 0.0;
      },
      "both");
  rejects([](PredictiveSettings& s) { s.prediction_step_s = 0.7; }, "whole multiple");
  rejects([](PredictiveSettings& s) { s.paper_learning_rate = 0.0; }, "paper_learning_rate");
  // The real-time iteration is a controller of its own.
  rejects([](PredictiveSettings& s) { s.optimizer = Optimizer::RealTimeIteration; },
          "RealTimeIteration");
}

// ---- Closed loop ----------------------------------------------------------------------------

struct NominalRun {
  sim::RunResult run;
  double max_error_after_transient_m = 0.0;
};

NominalRun nominal_lemniscate(Optimizer optimizer, double ts_s) {
  sim::Scenario s = sim::paper_lemniscate();
  s.robot.disturbance = plant::Disturbance::none();
  s.sample_time_s = ts_s;
  PredictiveSettings settings = anpc_test::track_settings(s);
  settings.optimizer = optimizer;
  NominalPredictor predictor = anpc_test::nominal_predictor(ts_s);
  ModelInverseFeedforward ff(s.robot.parameters, ts_s);
  PredictiveController c(anpc_test::track_context(s), settings, predictor, ff);
  const auto reference = sim::make_trajectory(s.trajectory);
  NominalRun r;
  // Never stopped as lost: the paper's optimiser diverges, and its whole run is what is checked.
  sim::ClosedLoopSettings loop = sim::closed_loop_settings(s, *reference);
  loop.lost_position_error_m = std::numeric_limits<double>::infinity();
  r.run = sim::run_closed_loop(loop, *reference, c);
  for (const auto& rec : r.run.samples) {
    if (rec.t_s >= 10.0) {
      r.max_error_after_transient_m =
          std::max(r.max_error_after_transient_m, rec.error.head<2>().norm());
    }
  }
  return r;
}

TEST(ClosedLoop, NominalModelTracksTheLemniscateWithinOneCentimetre) {
  const NominalRun r = nominal_lemniscate(Optimizer::GaussNewton, 0.5);
  ASSERT_EQ(r.run.samples.size(), 101U);
  EXPECT_LT(r.max_error_after_transient_m, 0.01);
  // Between the samples too (no ripple bought for low errors at the samples).
  EXPECT_LT(r.run.metrics.max_position_error_between_samples_m, 0.01);
  EXPECT_EQ(r.run.metrics.velocity_reversals_after_transient, 0);
  EXPECT_EQ(r.run.metrics.status_counts[static_cast<std::size_t>(Status::NonFinite)], 0);
  EXPECT_EQ(r.run.metrics.status_counts[static_cast<std::size_t>(Status::InvalidInput)], 0);
  RecordProperty("max_error_after_transient_m", std::to_string(r.max_error_after_transient_m));
  RecordProperty("max_error_between_samples_m",
                 std::to_string(r.run.metrics.max_position_error_between_samples_m));
  std::cout << "nominal lemniscate: max position error after 10 s " << r.max_error_after_transient_m
            << " m, between samples " << r.run.metrics.max_position_error_between_samples_m
            << " m\n";
}

TEST(ClosedLoop, EveryOptimiserGivesFiniteTorquesAtEverySampleTime) {
  for (const double ts : {0.1, 0.5, 1.0})
    for (const Optimizer o : {Optimizer::Paper, Optimizer::Gradient, Optimizer::GaussNewton}) {
      SCOPED_TRACE(::testing::Message() << to_string(o) << " Ts " << ts);
      const NominalRun r = nominal_lemniscate(o, ts);
      for (const auto& rec : r.run.samples) {
        ASSERT_TRUE(rec.tau.allFinite()) << "t " << rec.t_s;
        ASSERT_TRUE(rec.state.pose().allFinite()) << "t " << rec.t_s;
        EXPECT_NE(rec.status, Status::InvalidInput);
        // The paper's variant diverges (docs/control.md) and may fall back on NonFinite.
        if (o != Optimizer::Paper) {
          EXPECT_NE(rec.status, Status::NonFinite);
        }
      }
      std::cout << to_string(o) << " Ts " << ts << ": max position error after 10 s "
                << r.max_error_after_transient_m << " m\n";
      // Gauss-Newton tracks within a centimetre at every sampling time; exact gradient descent
      // is stable but slow to converge in 20 iterations (docs/control.md), so only finite.
      if (o == Optimizer::GaussNewton) {
        EXPECT_LT(r.max_error_after_transient_m, 0.01);
      }
    }
}

}  // namespace

namespace {

// The worst position error after t = 12.5 s of the nominal lemniscate run (no disturbance) in
// which sample `bad` (if >= 0) brings a non-finite measured pose or a non-finite reference.
double worst_error_with_one_bad_sample(int bad, bool bad_reference) {
  NominalPredictor predictor = anpc_test::nominal_predictor();
  ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
  PredictiveController c(anpc_test::track_context(sim::paper_lemniscate()),
                         anpc_test::track_settings(sim::paper_lemniscate()), predictor, ff);
  plant::Robot robot{plant::Robot::Settings{}};
  const trajectory::Lemniscate reference;
  const Pose start = trajectory::Lemniscate::paper_initial_pose();
  robot.reset({start.x(), start.y(), start.z(), 0, 0});
  c.reset(start);
  std::vector<Pose> window(static_cast<std::size_t>(c.horizon()) + 1);
  ControlInput input;
  input.reference = window;
  ControlOutput out;
  double worst = 0.0;
  for (int k = 0; k < 60; ++k) {
    const double t = 0.5 * k;
    reference.sample(t, 0.5, window);
    input.t_s = t;
    input.measured_pose = robot.state().pose();
    if (k == bad && bad_reference) window.back().x() = std::nan("");
    if (k == bad && !bad_reference) input.measured_pose.y() = std::nan("");
    const Status status = c.step(input, out);
    EXPECT_EQ(status == Status::InvalidInput, k == bad) << "k " << k;
    EXPECT_TRUE(out.tau.allFinite());
    if (t >= 12.5) {
      worst = std::max(worst, (reference.pose(t) - robot.state().pose()).head<2>().norm());
    }
    input.last_applied = robot.step(out.tau, 0.5);
  }
  return worst;
}

TEST(ClosedLoop, OneUnusableSampleDoesNotUpsetTheTracking) {
  const double clean = worst_error_with_one_bad_sample(-1, false);
  EXPECT_LT(clean, 0.01);
  for (const bool bad_reference : {false, true}) {
    SCOPED_TRACE(bad_reference ? "NaN in the reference" : "NaN in the pose");
    EXPECT_LT(worst_error_with_one_bad_sample(30, bad_reference), 2.0 * clean + 1e-3);
  }
}

}  // namespace
