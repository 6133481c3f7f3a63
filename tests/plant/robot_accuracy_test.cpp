// Accuracy of the plant's integrator: independence of the internal step, and agreement with an
// independent RK4 written here from the equations of the paper (eqs. 4, 8, 9).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "anpc/plant/robot.hpp"
#include "anpc_test/eigen_assert.hpp"
#include "torque_sequence.hpp"

namespace {
using anpc::PlantState;
using anpc::Torques;
using anpc::plant::Disturbance;
using anpc::plant::Robot;

using State5 = Eigen::Matrix<double, 5, 1>;  // (x, y, theta, v, omega)
constexpr double kTs = 0.5;
constexpr int kSamples = 200;
const PlantState kInitial{0.75, -0.25, std::numbers::pi / 2, 0, 0};

struct RunResult {
  PlantState final_state;
  double max_abs_v = 0.0;
  double max_abs_omega = 0.0;
};

RunResult run_robot(int panels, const std::vector<Torques>& torques) {
  Robot::Settings s;
  s.disturbance = Disturbance::paper();
  s.panels_per_sample = panels;
  Robot robot(s);
  robot.reset(kInitial);
  RunResult r;
  for (const Torques& tau : torques) {
    robot.step(tau, kTs);
    r.max_abs_v = std::max(r.max_abs_v, std::abs(robot.state().v_mps));
    r.max_abs_omega = std::max(r.max_abs_omega, std::abs(robot.state().omega_radps));
  }
  r.final_state = robot.state();
  return r;
}

// Torque sequences whose speeds reach close to 1 m/s and 3 rad/s, the fastest realistic ones.
anpc_test::TorqueSequenceSettings fast_sequence(std::uint64_t seed) {
  return {.sum_amplitude_Nm = 0.005,
          .diff_amplitude_Nm = 0.1,
          .max_sum_steps = 8,
          .max_diff_steps = 13,
          .seed = seed};
}

TEST(RobotAccuracy, HalvingTheInternalStepChangesNothing) {
  const int panels = Robot::Settings{}.panels_per_sample;
  double worst_position = 0.0, worst_heading = 0.0, max_v = 0.0, max_omega = 0.0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const auto torques = anpc_test::bounded_prbs_torques(kSamples, fast_sequence(seed));
    const RunResult coarse = run_robot(panels, torques);
    const RunResult fine = run_robot(2 * panels, torques);
    const PlantState& a = coarse.final_state;
    const PlantState& b = fine.final_state;
    worst_position = std::max(worst_position, std::hypot(a.x_m - b.x_m, a.y_m - b.y_m));
    worst_heading = std::max(worst_heading, std::abs(a.theta_rad - b.theta_rad));
    max_v = std::max(max_v, coarse.max_abs_v);
    max_omega = std::max(max_omega, coarse.max_abs_omega);
  }
  // The runs must be demanding but realistic.
  EXPECT_GT(max_v, 0.8);
  EXPECT_LT(max_v, 1.0);
  EXPECT_GT(max_omega, 2.5);
  EXPECT_LT(max_omega, 3.0);
  EXPECT_LT(worst_position, 1e-9);
  EXPECT_LT(worst_heading, 1e-9);
  RecordProperty("worst_position_change_m", std::to_string(worst_position));
  RecordProperty("worst_heading_change_rad", std::to_string(worst_heading));
}

// The right-hand side of eqs. 4, 8 and 9, written out here on purpose (not the library's).
State5 derivative(const State5& s, double t, const Torques& tau) {
  constexpr double M = 0.65, I = 0.36, L = 0.105, r = 0.033;
  const double tau_r = tau(0), tau_l = tau(1);
  const double d = 0.01 * std::sin(2.0 * t);  // the paper's disturbance, both channels
  State5 out;
  out << s(3) * std::cos(s(2)), s(3) * std::sin(s(2)), s(4), (tau_l + tau_r) / (M * r) + d,
      L * (tau_l - tau_r) / (2.0 * r * I) + d;
  return out;
}

State5 rk4_sample(State5 s, double t0, double ts, const Torques& tau, int substeps) {
  const double h = ts / substeps;
  for (int i = 0; i < substeps; ++i) {
    const double t = t0 + i * h;
    const State5 k1 = derivative(s, t, tau);
    const State5 k2 = derivative(s + 0.5 * h * k1, t + 0.5 * h, tau);
    const State5 k3 = derivative(s + 0.5 * h * k2, t + 0.5 * h, tau);
    const State5 k4 = derivative(s + h * k3, t + h, tau);
    s += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return s;
}

State5 as_vector(const PlantState& s) {
  return (State5() << s.x_m, s.y_m, s.theta_rad, s.v_mps, s.omega_radps).finished();
}

TEST(RobotAccuracy, AgreesWithAnIndependentRk4) {
  constexpr int kRk4Samples = 120;
  const auto torques = anpc_test::bounded_prbs_torques(kRk4Samples, fast_sequence(11));
  Robot::Settings settings;
  settings.disturbance = Disturbance::paper();
  Robot robot(settings);
  robot.reset(kInitial);
  State5 s = as_vector(kInitial);
  double worst = 0.0;
  for (int k = 0; k < kRk4Samples; ++k) {
    s = rk4_sample(s, k * kTs, kTs, torques[k], 2000);
    robot.step(torques[k], kTs);
    const State5 e = as_vector(robot.state()) - s;
    worst = std::max(worst, e.head<3>().cwiseAbs().maxCoeff());
    ASSERT_LT(e.head<2>().cwiseAbs().maxCoeff(), 1e-6) << "x, y at sample " << k;
    ASSERT_LT(std::abs(e(2)), 1e-6) << "theta at sample " << k;
    ASSERT_LT(e.tail<2>().cwiseAbs().maxCoeff(), 1e-6) << "v, omega at sample " << k;
  }
  // The robot moved substantially, so the agreement means something.
  EXPECT_GT(std::hypot(s(0) - kInitial.x_m, s(1) - kInitial.y_m), 0.5);
  RecordProperty("worst_difference_to_rk4", std::to_string(worst));
}

TEST(RobotAccuracy, StateDerivativeMatchesTheEquations) {
  const Disturbance d = Disturbance::paper();
  const anpc::plant::Parameters p;
  for (const auto& [s, t, tau] :
       {std::tuple{PlantState{0.1, 0.2, 0.3, 0.4, 0.5}, 0.7, Torques(0.01, -0.02)},
        std::tuple{PlantState{-1, 2, -2.5, -0.3, 1.5}, 13.1, Torques(-0.004, 0.1)},
        std::tuple{PlantState{0, 0, 0, 0, 0}, 0.0, Torques(0, 0)}}) {
    EXPECT_MATRIX_NEAR(anpc::plant::state_derivative(p, d, s, t, tau),
                       derivative(as_vector(s), t, tau), 1e-14);
  }
}

}  // namespace
