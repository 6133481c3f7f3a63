// The plant with a non-ideal drivetrain (include/anpc/plant/robot.hpp): wheel friction, motor
// lag and unequal wheel radii, each alone against its closed form; with parameter events; the
// accuracy of its RK4 (which sets Robot::Settings::rk4_steps_per_panel); and validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "anpc/plant/robot.hpp"
#include "torque_sequence.hpp"

namespace {
using anpc::PlantState;
using anpc::Torques;
using anpc::plant::Disturbance;
using anpc::plant::Drivetrain;
using anpc::plant::Parameters;
using anpc::plant::Robot;
using anpc::plant::WheelFriction;

// The paper's parameters, written out rather than read from the library.
constexpr double kMass = 0.65, kInertia = 0.36, kAxle = 0.105, kRadius = 0.033;

Robot robot_with(const Drivetrain& d, std::vector<anpc::plant::ParameterEvent> events = {}) {
  Robot::Settings s;
  s.drivetrain = d;
  s.events = std::move(events);
  return Robot(s);
}

Drivetrain viscous(double b) {
  Drivetrain d;
  d.right.viscous_Nms = d.left.viscous_Nms = b;
  return d;
}

Drivetrain coulomb(double c) {
  Drivetrain d;
  d.right.coulomb_Nm = d.left.coulomb_Nm = c;
  return d;
}

TEST(Drivetrain, DefaultIsIdealAndAnySettingIsNot) {
  EXPECT_TRUE(Drivetrain{}.ideal());
  EXPECT_FALSE(viscous(1e-4).ideal());
  EXPECT_FALSE(coulomb(1e-4).ideal());
  Drivetrain d;
  d.actuator_time_constant_s = 0.01;
  EXPECT_FALSE(d.ideal());
  d = {};
  d.wheel_radius_left_m = kRadius;
  EXPECT_FALSE(d.ideal());
}

// Viscous friction alone, no torque: v and omega decay as exp(-t / tau) with
// tau_v = M r^2 / (2 b) and tau_omega = 2 r^2 I / (b L^2); on a straight line x follows.
TEST(Drivetrain, ViscousFrictionDecaysExponentially) {
  const double b = 5e-4;
  const double tau_v = kMass * kRadius * kRadius / (2 * b);
  const double tau_w = 2 * kRadius * kRadius * kInertia / (b * kAxle * kAxle);
  Robot straight = robot_with(viscous(b));
  const double v0 = 0.3;
  straight.reset({0.1, 0.2, 0.0, v0, 0.0});
  Robot turning = robot_with(viscous(b));
  const double w0 = 1.5;
  turning.reset({0, 0, 0, 0, w0});
  for (int k = 1; k <= 10; ++k) {
    straight.step(Torques::Zero(), 0.5);
    turning.step(Torques::Zero(), 0.5);
    const double t = 0.5 * k;
    EXPECT_NEAR(straight.state().v_mps, v0 * std::exp(-t / tau_v), 1e-10) << t;
    EXPECT_NEAR(straight.state().x_m, 0.1 + v0 * tau_v * (1 - std::exp(-t / tau_v)), 1e-10);
    EXPECT_NEAR(straight.state().y_m, 0.2, 1e-15);
    EXPECT_NEAR(turning.state().omega_radps, w0 * std::exp(-t / tau_w), 1e-10) << t;
    EXPECT_NEAR(turning.state().theta_rad, w0 * tau_w * (1 - std::exp(-t / tau_w)), 1e-10);
    EXPECT_NEAR(turning.state().v_mps, 0.0, 1e-15);
  }
}

// Under constant torques viscous friction gives v -> tau r / b per wheel torque tau and
// omega -> (tau_L - tau_R) r / (b L), approached as 1 - exp(-t / tau).
TEST(Drivetrain, ViscousFrictionSteadyStateUnderConstantTorque) {
  const double b = 5e-4;
  const double tau_v = kMass * kRadius * kRadius / (2 * b);
  const double tau_w = 2 * kRadius * kRadius * kInertia / (b * kAxle * kAxle);
  const double sum = 0.002, diff = 0.001;  // tau_R + tau_L, tau_L - tau_R
  const Torques tau(0.5 * (sum - diff), 0.5 * (sum + diff));
  const double v_ss = 0.5 * sum * kRadius / b, w_ss = diff * kRadius / (b * kAxle);
  Robot robot = robot_with(viscous(b));
  for (int k = 1; k <= 40; ++k) {
    robot.step(tau, 0.5);
    const double t = 0.5 * k;
    EXPECT_NEAR(robot.state().v_mps, v_ss * (1 - std::exp(-t / tau_v)), 1e-10) << t;
    EXPECT_NEAR(robot.state().omega_radps, w_ss * (1 - std::exp(-t / tau_w)), 1e-10) << t;
  }
  EXPECT_NEAR(robot.state().v_mps, v_ss, 1e-10);  // 20 s is 28 tau_v
}

// Coulomb friction alone, coasting straight: v falls at 2 c / (M r) to rest at
// t* = v0 M r / (2 c), and the robot then stays exactly at rest.
TEST(Drivetrain, CoulombFrictionStopsAtConstantDecelerationAndHolds) {
  const double c = 1e-3, v0 = 0.2;
  const double a = 2 * c / (kMass * kRadius);
  const double t_stop = v0 / a;  // 2.145 s, inside a sample
  Robot robot = robot_with(coulomb(c));
  robot.reset({0, 0, 0, v0, 0});
  for (int k = 1; k <= 12; ++k) {
    robot.step(Torques::Zero(), 0.5);
    const double t = std::min(0.5 * k, t_stop);
    EXPECT_NEAR(robot.state().v_mps, v0 - a * t, 1e-12) << t;
    EXPECT_NEAR(robot.state().x_m, v0 * t - 0.5 * a * t * t, 1e-12) << t;
    if (0.5 * k > t_stop) {
      EXPECT_EQ(robot.state().v_mps, 0.0) << "no creep across zero at " << 0.5 * k;
      EXPECT_EQ(robot.state().omega_radps, 0.0);
    }
  }
}

TEST(Drivetrain, CoulombFrictionStopsATurnOnTheSpot) {
  const double c = 1e-3, w0 = 0.02;
  const double a = kAxle * c / (kRadius * kInertia);  // each wheel's c against the turn
  const double t_stop = w0 / a;
  Robot robot = robot_with(coulomb(c));
  robot.reset({0, 0, 0, 0, w0});
  for (int k = 1; k <= 12; ++k) {
    robot.step(Torques::Zero(), 0.5);
    const double t = std::min(0.5 * k, t_stop);
    EXPECT_NEAR(robot.state().omega_radps, w0 - a * t, 1e-12) << t;
    EXPECT_NEAR(robot.state().theta_rad, w0 * t - 0.5 * a * t * t, 1e-12) << t;
    if (0.5 * k > t_stop) {
      EXPECT_EQ(robot.state().omega_radps, 0.0);
    }
  }
}

// At rest, a torque below the Coulomb level moves nothing; above it the robot breaks away with
// acceleration 2 (tau - c) / (M r), including when the torque rises past c mid-run.
TEST(Drivetrain, CoulombFrictionHoldsBelowTheLevelAndBreaksAwayAbove) {
  const double c = 1e-3;
  Robot robot = robot_with(coulomb(c));
  for (int k = 0; k < 6; ++k) robot.step(Torques(0.9 * c, -0.7 * c), 0.5);
  EXPECT_EQ(robot.state().v_mps, 0.0);
  EXPECT_EQ(robot.state().omega_radps, 0.0);
  EXPECT_EQ(robot.state().x_m, 0.0);
  EXPECT_EQ(robot.state().theta_rad, 0.0);
  const double tau = 1.5 * c, a = 2 * (tau - c) / (kMass * kRadius);
  for (int k = 1; k <= 4; ++k) {
    robot.step(Torques(tau, tau), 0.5);
    const double t = 0.5 * k;
    EXPECT_NEAR(robot.state().v_mps, a * t, 1e-12);
    EXPECT_NEAR(robot.state().x_m, 0.5 * a * t * t, 1e-12);
  }
}

// A first-order motor from rest under a constant command tau_c: tau(t) = tau_c (1 - e^(-t/T)),
// so v(t) = 2 tau_c / (M r) (t - T (1 - e^(-t/T))) for equal commands.
TEST(Drivetrain, ActuatorLagIsFirstOrder) {
  Drivetrain d;
  d.actuator_time_constant_s = 0.05;
  const double T = d.actuator_time_constant_s, tau_c = 0.002, g = 2 * tau_c / (kMass * kRadius);
  Robot robot = robot_with(d);
  for (int k = 1; k <= 4; ++k) {
    robot.step(Torques(tau_c, tau_c), 0.25);
    const double t = 0.25 * k, decay = std::exp(-t / T);
    EXPECT_NEAR(robot.motor_torques().x(), tau_c * (1 - decay), 1e-7 * tau_c) << t;
    EXPECT_NEAR(robot.motor_torques().y(), tau_c * (1 - decay), 1e-7 * tau_c) << t;
    EXPECT_NEAR(robot.state().v_mps, g * (t - T * (1 - decay)), 1e-9) << t;
    EXPECT_NEAR(robot.state().x_m, g * (0.5 * t * t - T * t + T * T * (1 - decay)), 1e-9) << t;
  }
  // After a command change the torque relaxes from where it was.
  const Torques before = robot.motor_torques();
  robot.step(Torques(-tau_c, 0.0), 0.1);
  const double decay = std::exp(-0.1 / T);
  EXPECT_NEAR(robot.motor_torques().x(), -tau_c + (before.x() + tau_c) * decay, 1e-7 * tau_c);
  EXPECT_NEAR(robot.motor_torques().y(), before.y() * decay, 1e-7 * tau_c);
  robot.reset({});
  EXPECT_EQ(robot.motor_torques(), Torques::Zero());
}

// Unequal radii, constant equal wheel speeds w: v = (r_R + r_L) w / 2 and
// omega = (r_L - r_R) w / L, a circle of radius v / omega; each wheel turns by w t.
TEST(Drivetrain, UnequalRadiiAtConstantWheelSpeedsDriveACircle) {
  Drivetrain d;
  d.wheel_radius_right_m = 1.02 * kRadius;
  const double r_R = *d.wheel_radius_right_m, r_L = kRadius, w = 5.0;
  const double v = 0.5 * (r_R + r_L) * w, omega = (r_L - r_R) * w / kAxle;
  Robot robot = robot_with(d);
  robot.reset({0, 0, 0.3, v, omega});
  const double radius = v / omega;  // negative: clockwise, the larger right wheel pushes left
  for (int k = 1; k <= 20; ++k) {
    robot.step(Torques::Zero(), 0.5);
    const double t = 0.5 * k, theta = 0.3 + omega * t;
    const PlantState& s = robot.state();
    EXPECT_NEAR(s.theta_rad, theta, 1e-12);
    EXPECT_NEAR(s.x_m, radius * (std::sin(theta) - std::sin(0.3)), 1e-10) << t;
    EXPECT_NEAR(s.y_m, -radius * (std::cos(theta) - std::cos(0.3)), 1e-10) << t;
    EXPECT_NEAR(s.wheel_angle_right_rad, w * t, 1e-10);
    EXPECT_NEAR(s.wheel_angle_left_rad, w * t, 1e-10);
    EXPECT_NEAR(s.v_mps, v, 1e-14);
    EXPECT_NEAR(s.omega_radps, omega, 1e-14);
  }
}

// Each wheel's torque acts at its own radius: equal torques on unequal wheels accelerate at
// v_dot = tau (1 / r_R + 1 / r_L) / M and turn at omega_dot = L tau (1 / r_L - 1 / r_R) / (2 I).
TEST(Drivetrain, UnequalRadiiMapEachTorqueThroughItsOwnRadius) {
  Drivetrain d;
  d.wheel_radius_left_m = 0.97 * kRadius;
  const double r_R = kRadius, r_L = *d.wheel_radius_left_m, tau = 0.001;
  const double a_v = tau * (1 / r_R + 1 / r_L) / kMass;
  const double a_w = kAxle * tau * (1 / r_L - 1 / r_R) / (2 * kInertia);
  Robot robot = robot_with(d);
  for (int k = 1; k <= 6; ++k) {
    robot.step(Torques(tau, tau), 0.5);
    const double t = 0.5 * k;
    EXPECT_NEAR(robot.state().v_mps, a_v * t, 1e-11);
    EXPECT_NEAR(robot.state().omega_radps, a_w * t, 1e-11);  // round-off of omega from the wheels
    EXPECT_NEAR(robot.state().theta_rad, 0.5 * a_w * t * t, 1e-12);
  }
}

// A payload event inside a sample changes tau_v = M r^2 / (2 b) from its own time on.
TEST(Drivetrain, ParameterEventsComposeWithFriction) {
  const double b = 5e-4, v0 = 0.3, t_event = 1.3;
  Parameters heavy;
  heavy.mass_kg = 2 * kMass;
  Robot robot = robot_with(viscous(b), {{t_event, heavy}});
  robot.reset({0, 0, 0, v0, 0});
  const double tau_1 = kMass * kRadius * kRadius / (2 * b), tau_2 = 2 * tau_1;
  for (int k = 1; k <= 8; ++k) {
    robot.step(Torques::Zero(), 0.5);
    const double t = 0.5 * k;
    const double expected =
        t <= t_event ? v0 * std::exp(-t / tau_1)
                     : v0 * std::exp(-t_event / tau_1) * std::exp(-(t - t_event) / tau_2);
    EXPECT_NEAR(robot.state().v_mps, expected, 1e-10) << t;
  }
  EXPECT_EQ(robot.parameters().mass_kg, 2 * kMass);
}

// Friction, lag and radii of the order of configs/mismatch.yaml's (a stronger viscous friction,
// which keeps the test torques' speeds realistic).
Drivetrain mismatch() {
  Drivetrain d;
  d.right = d.left = WheelFriction{5e-4, 1e-3};
  d.actuator_time_constant_s = 0.05;
  d.wheel_radius_right_m = 1.02 * kRadius;
  return d;
}

PlantState run(int steps_per_panel, const std::vector<Torques>& torques, double& max_v,
               double& max_omega) {
  Robot::Settings s;
  s.drivetrain = mismatch();
  s.disturbance = Disturbance::paper();
  s.rk4_steps_per_panel = steps_per_panel;
  Robot robot(s);
  robot.reset({0.75, -0.25, std::numbers::pi / 2, 0, 0});
  for (const Torques& tau : torques) {
    robot.step(tau, 0.5);
    max_v = std::max(max_v, std::abs(robot.state().v_mps));
    max_omega = std::max(max_omega, std::abs(robot.state().omega_radps));
  }
  return robot.state();
}

// Doubling the RK4 steps moves the pose by less than 1e-8 m after 200 samples of 0.5 s at up to
// 1 m/s and 3 rad/s: the criterion that chose rk4_steps_per_panel (measured: 6e-9 m).
TEST(DrivetrainAccuracy, DoublingTheRk4StepsChangesNothing) {
  const int steps = Robot::Settings{}.rk4_steps_per_panel;
  double worst = 0.0, max_v = 0.0, max_omega = 0.0;
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    // Torques past the friction, so that the speeds are as in robot_accuracy_test.
    const auto torques = anpc_test::bounded_prbs_torques(200, {.sum_amplitude_Nm = 0.02,
                                                               .diff_amplitude_Nm = 0.1,
                                                               .max_sum_steps = 2,
                                                               .max_diff_steps = 13,
                                                               .seed = seed});
    double unused_v = 0.0, unused_w = 0.0;
    const PlantState a = run(steps, torques, max_v, max_omega);
    const PlantState b = run(2 * steps, torques, unused_v, unused_w);
    worst = std::max(worst, std::hypot(a.x_m - b.x_m, a.y_m - b.y_m));
  }
  EXPECT_GT(max_v, 0.3);
  EXPECT_LT(max_v, 1.0);
  EXPECT_GT(max_omega, 1.0);
  EXPECT_LT(max_omega, 3.0);
  EXPECT_LT(worst, 1e-8);
  char worst_text[32];
  std::snprintf(worst_text, sizeof worst_text, "%.3g", worst);
  RecordProperty("worst_position_change_m", worst_text);
  RecordProperty("max_v_mps", std::to_string(max_v));
  RecordProperty("max_omega_radps", std::to_string(max_omega));
}

void expect_rejected(const Drivetrain& d, const std::string& names) {
  Robot::Settings s;
  s.drivetrain = d;
  try {
    Robot robot(s);
    FAIL() << "accepted a bad " << names;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(names), std::string::npos) << e.what();
  }
}

TEST(Drivetrain, BadValuesAreRejectedByName) {
  Drivetrain d;
  d.right.viscous_Nms = -1e-4;
  expect_rejected(d, "viscous friction of the right wheel");
  d = {};
  d.left.coulomb_Nm = std::nan("");
  expect_rejected(d, "Coulomb friction of the left wheel");
  d = {};
  d.actuator_time_constant_s = -0.1;
  expect_rejected(d, "actuator_time_constant_s");
  d = {};
  d.wheel_radius_left_m = 0.0;
  expect_rejected(d, "wheel_radius_left_m");
  d = {};
  d.wheel_radius_right_m = std::numeric_limits<double>::infinity();
  expect_rejected(d, "wheel_radius_right_m");
  Robot::Settings s;
  s.rk4_steps_per_panel = 0;
  EXPECT_THROW(Robot{s}, std::invalid_argument);
}

}  // namespace
