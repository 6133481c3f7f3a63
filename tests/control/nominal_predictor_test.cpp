// The nominal physics model as the controller's predictor: its step Jacobians against finite
// differences, its step against the plant's own integrator, and the velocity estimate of
// observe() on a noise-free run of the nominal plant.
#include "anpc/control/nominal_predictor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "anpc/plant/robot.hpp"
#include "anpc_test/eigen_assert.hpp"
#include "anpc_test/finite_difference.hpp"

namespace {
using anpc::PlantState;
using anpc::Pose;
using anpc::Torques;
using anpc::control::NominalPredictor;
using anpc::plant::Disturbance;
using anpc::plant::Parameters;
using anpc::plant::Robot;

constexpr double kPi = std::numbers::pi;

NominalPredictor make_predictor(double ts_s = 0.5, int panels = 2, Parameters p = {}) {
  NominalPredictor::Settings s;
  s.parameters = p;
  s.sample_time_s = ts_s;
  s.panels = panels;
  return NominalPredictor(s);
}

// A state within the working region: |v| <= 1 m/s, |omega| <= 3 rad/s, any heading.
Eigen::VectorXd random_state(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd z(5);
  z << 2.0 * u(rng), 2.0 * u(rng), 3.0 * kPi * u(rng), u(rng), 3.0 * u(rng);
  return z;
}

// Torques of the size the controller uses: a small sum (linear) and a larger difference (turn).
Torques random_torques(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double sum = 0.02 * u(rng), difference = 0.3 * u(rng);
  return {0.5 * (sum - difference), 0.5 * (sum + difference)};
}

std::vector<Torques> random_torque_sequence(unsigned seed, std::size_t n) {
  std::mt19937 rng(seed);
  std::vector<Torques> torques(n);
  for (auto& t : torques) t = random_torques(rng);
  return torques;
}

Eigen::VectorXd next_state(const NominalPredictor& p, const Eigen::VectorXd& z,
                           const Torques& tau) {
  Eigen::VectorXd out(5);
  p.step(z, tau, out, nullptr, nullptr);
  return out;
}

TEST(NominalPredictor, StepJacobiansMatchFiniteDifferences) {
  std::mt19937 rng(11);
  for (const double ts : {0.1, 0.5, 1.0}) {
    const NominalPredictor p = make_predictor(ts);
    for (int trial = 0; trial < 50; ++trial) {
      SCOPED_TRACE(::testing::Message() << "ts " << ts << " trial " << trial);
      const Eigen::VectorXd z = random_state(rng);
      const Torques tau = random_torques(rng);
      Eigen::VectorXd z_next(5);
      Eigen::MatrixXd a(5, 5), b(5, 2);
      p.step(z, tau, z_next, &a, &b);
      EXPECT_MATRIX_NEAR(z_next, next_state(p, z, tau), 0.0);  // the Jacobians change nothing
      EXPECT_TRUE(anpc_test::check_jacobian(
          [&](const Eigen::VectorXd& zz) { return next_state(p, zz, tau); }, z, a, 1e-7, 1e-9));
      EXPECT_TRUE(anpc_test::check_jacobian(
          [&](const Eigen::VectorXd& t) { return next_state(p, z, Torques(t)); }, tau, b, 1e-7,
          1e-9));
    }
  }
}

TEST(NominalPredictor, OnlyOneJacobianMayBeAsked) {
  const NominalPredictor p = make_predictor();
  Eigen::VectorXd z(5), z_next(5);
  z << 0.1, 0.2, 0.3, 0.4, 0.5;
  Eigen::MatrixXd a(5, 5), b(5, 2), a_only(5, 5), b_only(5, 2);
  p.step(z, {0.01, 0.03}, z_next, &a, &b);
  p.step(z, {0.01, 0.03}, z_next, &a_only, nullptr);
  p.step(z, {0.01, 0.03}, z_next, nullptr, &b_only);
  EXPECT_MATRIX_NEAR(a_only, a, 0.0);
  EXPECT_MATRIX_NEAR(b_only, b, 0.0);
}

TEST(NominalPredictor, TangentStepIsTheStepJacobianTimesTheDirections) {
  std::mt19937 rng(13);
  std::normal_distribution<double> normal(0.0, 1.0);
  const NominalPredictor p = make_predictor();
  for (const int m : {0, 1, 7}) {
    const Eigen::VectorXd z = random_state(rng);
    const Torques tau = random_torques(rng);
    Eigen::MatrixXd directions(5, m), a(5, 5), b(5, 2), b_tangent(5, 2), tangent(5, m);
    for (Eigen::Index i = 0; i < directions.size(); ++i) directions.data()[i] = normal(rng);
    Eigen::VectorXd z_next(5), z_next_tangent(5);
    p.step(z, tau, z_next, &a, &b);
    p.step_sensitivity(z, tau, z_next_tangent, directions, tangent, &b_tangent);
    EXPECT_MATRIX_NEAR(z_next_tangent, z_next, 0.0);
    EXPECT_MATRIX_NEAR(b_tangent, b, 0.0);
    const Eigen::MatrixXd expected = a * directions;
    if (m > 0) {
      EXPECT_MATRIX_NEAR(tangent, expected, 1e-14 * (1.0 + expected.norm()));
    }
    // The adjoint step: the transposed Jacobians applied to a weight vector.
    Eigen::VectorXd weights(5), w_state(5);
    for (Eigen::Index i = 0; i < 5; ++i) weights[i] = normal(rng);
    Torques w_tau;
    ASSERT_TRUE(p.step_adjoint(z, tau, weights, w_state, w_tau));
    EXPECT_MATRIX_NEAR(w_state, Eigen::VectorXd(a.transpose() * weights), 1e-14 * weights.norm());
    EXPECT_MATRIX_NEAR(w_tau, Torques(b.transpose() * weights), 1e-14 * weights.norm());
  }
}

TEST(NominalPredictor, StepAgreesWithThePlantsIntegrator) {
  std::mt19937 rng(12);
  Parameters heavy;
  heavy.mass_kg = 1.3;
  heavy.inertia_kgm2 = 0.5;
  for (const Parameters& params : {Parameters{}, heavy}) {
    const NominalPredictor p = make_predictor(0.5, 2, params);
    double worst = 0.0;
    for (int trial = 0; trial < 200; ++trial) {
      const Eigen::VectorXd z = random_state(rng);
      const Torques tau = random_torques(rng);
      const PlantState s0{z[0], z[1], z[2], z[3], z[4]};
      // A much finer integration of the same plant: the nominal step must be as accurate.
      const PlantState s1 =
          anpc::plant::integrate_interval(params, Disturbance::none(), s0, 3.7, 0.5, tau, 32);
      Eigen::VectorXd expected(5);
      expected << s1.x_m, s1.y_m, s1.theta_rad, s1.v_mps, s1.omega_radps;
      const Eigen::VectorXd got = next_state(p, z, tau);
      EXPECT_MATRIX_NEAR(got, expected, 1e-9) << "trial " << trial;
      worst = std::max(worst, (got - expected).cwiseAbs().maxCoeff());
    }
    RecordProperty("worst_difference", std::to_string(worst));
  }
}

TEST(NominalPredictor, ClosedFormsOfAStraightRunAndATurnOnTheSpot) {
  const Parameters params;
  const NominalPredictor p = make_predictor(0.5, 2, params);
  const double ts = 0.5, heading = 0.7;
  // Equal torques from rest: v = gv (2 tau) t, s = gv tau t^2 along the heading.
  const double tau = 0.003;
  Eigen::VectorXd z(5);
  z << 0.2, -0.1, heading, 0.0, 0.0;
  const Eigen::VectorXd straight = next_state(p, z, {tau, tau});
  const double s = params.linear_gain() * tau * ts * ts;
  EXPECT_NEAR(straight[0], 0.2 + s * std::cos(heading), 1e-15);
  EXPECT_NEAR(straight[1], -0.1 + s * std::sin(heading), 1e-15);
  EXPECT_NEAR(straight[2], heading, 1e-15);
  EXPECT_NEAR(straight[3], 2.0 * params.linear_gain() * tau * ts, 1e-15);
  EXPECT_NEAR(straight[4], 0.0, 1e-15);
  // Opposite torques, larger on the left: a counter-clockwise turn on the spot (paper's sign).
  const Eigen::VectorXd turn = next_state(p, z, {-0.05, 0.05});
  EXPECT_NEAR(turn[0], 0.2, 1e-15);
  EXPECT_NEAR(turn[1], -0.1, 1e-15);
  EXPECT_NEAR(turn[2], heading + 0.5 * params.angular_gain() * 0.1 * ts * ts, 1e-14);
  EXPECT_NEAR(turn[4], params.angular_gain() * 0.1 * ts, 1e-14);
  EXPECT_GT(turn[4], 0.0);
}

// Drives the nominal plant (no disturbance, no noise) with `torque(k)` and feeds its poses and
// applied torques to observe(); returns the worst |v_est - v| and |omega_est - omega|.
template <typename TorqueOf>
Eigen::Vector2d worst_velocity_error(TorqueOf torque, int samples, double ts_s = 0.5) {
  Robot robot{Robot::Settings{}};
  NominalPredictor p = make_predictor(ts_s);
  const PlantState start{0.3, -0.2, 0.4, 0.0, 0.0};
  robot.reset(start);
  p.reset(start.pose());
  Torques last = Torques::Zero();
  Eigen::Vector2d worst = Eigen::Vector2d::Zero();
  Eigen::VectorXd z(5);
  for (int k = 0; k <= samples; ++k) {
    p.observe(robot.state().pose(), last);
    p.current_state(z);
    EXPECT_MATRIX_NEAR(z.head<3>(), robot.state().pose(), 0.0);
    worst = worst.cwiseMax(Eigen::Vector2d(std::abs(z[3] - robot.state().v_mps),
                                           std::abs(z[4] - robot.state().omega_radps)));
    last = robot.step(torque(k), ts_s);
  }
  return worst;
}

TEST(NominalPredictor, ObserveRecoversTheVelocitiesOfAStraightRun) {
  // Changing but equal torques: a straight line with varying acceleration.
  const Eigen::Vector2d worst =
      worst_velocity_error([](int k) { return Torques::Constant(0.004 * std::sin(0.3 * k)); }, 80);
  EXPECT_LT(worst.x(), 1e-12);
  EXPECT_LT(worst.y(), 1e-12);
}

TEST(NominalPredictor, ObserveRecoversTheVelocitiesOfAConstantCurvatureRun) {
  // A push, then coasting on a constant-curvature arc (v and omega constant).
  const Eigen::Vector2d worst = worst_velocity_error(
      [](int k) { return k == 0 ? Torques(0.002, 0.03) : Torques(0.0, 0.0); }, 40);
  EXPECT_LT(worst.x(), 1e-12);
  EXPECT_LT(worst.y(), 1e-12);
}

TEST(NominalPredictor, ObserveRecoversOmegaExactlyUnderAnyTorques) {
  const std::vector<Torques> torques = random_torque_sequence(13, 101);
  const Eigen::Vector2d worst =
      worst_velocity_error([&](int k) { return torques[static_cast<std::size_t>(k)]; }, 100);
  // Heading change over a sample = omega0 ts + a_w ts^2 / 2 is exact for any torques.
  EXPECT_LT(worst.y(), 1e-10);
}

TEST(NominalPredictor, ObserveRecoversVExactlyUnderAnyTorques) {
  // With omega known from the heading change, the chord is linear in v: exact to the
  // quadrature's accuracy even when the angular acceleration bends the path within a sample.
  const std::vector<Torques> torques = random_torque_sequence(13, 101);
  const Eigen::Vector2d worst =
      worst_velocity_error([&](int k) { return torques[static_cast<std::size_t>(k)]; }, 100);
  EXPECT_LT(worst.x(), 1e-9) << "worst |v_est - v| " << worst.x() << " m/s";
}

TEST(NominalPredictor, RejectsBadSettings) {
  NominalPredictor::Settings s;
  s.sample_time_s = 0.0;
  EXPECT_THROW(NominalPredictor{s}, std::invalid_argument);
  s.sample_time_s = 0.5;
  s.panels = 0;
  EXPECT_THROW(NominalPredictor{s}, std::invalid_argument);
  s.panels = 2;
  s.parameters.mass_kg = -1.0;
  EXPECT_THROW(NominalPredictor{s}, std::invalid_argument);
}

TEST(NominalPredictor, ALostMeasurementCoastsOnTheModel) {
  NominalPredictor p = make_predictor();
  p.reset({0.0, 0.0, 0.0});
  p.observe({0.0, 0.0, 0.0}, {0.0, 0.0});
  p.observe({0.01, 0.0, 0.0}, {0.001, 0.001});
  Eigen::VectorXd before(5), after(5), predicted(5);
  p.current_state(before);
  const Torques tau(0.002, -0.001);
  p.step(before, tau, predicted, nullptr, nullptr);
  p.observe({std::nan(""), 0.0, 0.0}, tau);
  p.current_state(after);
  EXPECT_MATRIX_NEAR(after, predicted, 0.0);
  // Non-finite torques carry no information: the estimate stays.
  p.observe({0.0, std::numeric_limits<double>::infinity(), 0.0}, {std::nan(""), 0.0});
  p.current_state(before);
  EXPECT_MATRIX_NEAR(before, after, 0.0);
}

TEST(NominalPredictor, TheEstimateAfterALostMeasurementIsExact) {
  Robot robot{Robot::Settings{}};
  NominalPredictor p = make_predictor(0.5);
  const PlantState start{0.3, -0.2, 0.4, 0.0, 0.0};
  robot.reset(start);
  p.reset(start.pose());
  const std::vector<Torques> torques = random_torque_sequence(7, 41);
  Torques last = Torques::Zero();
  Eigen::VectorXd z(5);
  double worst = 0.0;
  for (int k = 0; k <= 40; ++k) {
    Pose measured = robot.state().pose();
    if (k == 20) measured.x() = std::nan("");
    p.observe(measured, last);
    p.current_state(z);
    if (k != 20) {
      worst = std::max({worst, std::abs(z[3] - robot.state().v_mps),
                        std::abs(z[4] - robot.state().omega_radps)});
    }
    last = robot.step(torques[static_cast<std::size_t>(k)], 0.5);
  }
  EXPECT_LT(worst, 1e-9);
}

}  // namespace
