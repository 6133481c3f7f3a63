// control::limit_motion against its closed form on the catalogue robot (eqs. 8-9 without the
// disturbance): v(t + Ts) = v + Ts (tau_R + tau_L) / (M r),
// omega(t + Ts) = omega + Ts L (tau_L - tau_R) / (2 r I).
#include <gtest/gtest.h>

#include <random>

#include "anpc/control/motion_limits.hpp"
#include "anpc_test/eigen_assert.hpp"

namespace {
using namespace anpc;
using control::limit_motion;
using control::MotionLimits;

constexpr double kTs = 0.5;

Eigen::Vector2d end_velocity(const plant::Parameters& p, const Eigen::Vector2d& v,
                             const Torques& tau) {
  return {v.x() + kTs * (tau.x() + tau.y()) / (p.mass_kg * p.wheel_radius_m),
          v.y() + kTs * p.axle_length_m * (tau.y() - tau.x()) /
                      (2.0 * p.wheel_radius_m * p.inertia_kgm2)};
}

TEST(MotionLimits, TorquesWithinTheLimitsPassUnchanged) {
  const plant::Parameters p;
  const MotionLimits limits;  // 0.5 m/s forward, none backwards, 2 pi rad/s
  const Torques tau(0.001, 0.002);
  const Eigen::Vector2d v(0.2, 0.1);
  ASSERT_LT(end_velocity(p, v, tau).x(), limits.max_speed_mps);
  EXPECT_EQ(limit_motion(limits, p, kTs, v, tau, {}), tau);
  // No limits at all: the wheel limits only.
  plant::TorqueLimits wheels;
  wheels.max_abs_left_Nm = 0.001;
  EXPECT_MATRIX_NEAR(limit_motion(MotionLimits::none(), p, kTs, v, {5.0, -5.0}, wheels),
                     Torques(5.0, -0.001), 0.0);
}

TEST(MotionLimits, TheEndVelocityStopsAtEachLimitAndTheOtherAccelerationIsKept) {
  const plant::Parameters p;
  MotionLimits limits;
  limits.max_speed_mps = 0.3;
  limits.max_reverse_speed_mps = 0.1;
  limits.max_angular_speed_radps = 0.5;
  const Eigen::Vector2d v(0.25, 0.0);
  // Far too fast forward, a small turn: v ends at the limit, omega as asked.
  const Torques fast(0.2, 0.2001);
  const Torques limited = limit_motion(limits, p, kTs, v, fast, {});
  const Eigen::Vector2d asked = end_velocity(p, v, fast);
  const Eigen::Vector2d got = end_velocity(p, v, limited);
  EXPECT_NEAR(got.x(), 0.3, 1e-12);
  EXPECT_NEAR(got.y(), asked.y(), 1e-12);
  // Backwards beyond the reverse limit and turning too fast.
  const Torques back(-0.35, 0.0);
  const Eigen::Vector2d got_back = end_velocity(p, v, limit_motion(limits, p, kTs, v, back, {}));
  EXPECT_NEAR(got_back.x(), -0.1, 1e-12);
  EXPECT_NEAR(got_back.y(), 0.5, 1e-12);
}

TEST(MotionLimits, BeyondTheLimitAlreadyTheRobotIsBroughtBackToIt) {
  const plant::Parameters p;
  MotionLimits limits;
  limits.max_speed_mps = 0.3;
  limits.max_reverse_speed_mps = 0.0;
  // Pushed to 0.4 m/s (a disturbance): accelerating is turned into braking back to 0.3, and a
  // harder brake than that is left as asked.
  const Eigen::Vector2d v(0.4, 0.0);
  EXPECT_NEAR(end_velocity(p, v, limit_motion(limits, p, kTs, v, {0.1, 0.1}, {})).x(), 0.3, 1e-12);
  const Torques brake(-0.005, -0.005);
  ASSERT_LT(end_velocity(p, v, brake).x(), 0.3);
  EXPECT_EQ(limit_motion(limits, p, kTs, v, brake, {}), brake);
  // Rolling backwards at -0.05 with reverse forbidden: back to a stop at least.
  const Eigen::Vector2d rolling(-0.05, 0.0);
  EXPECT_NEAR(end_velocity(p, rolling, limit_motion(limits, p, kTs, rolling, {-0.1, -0.1}, {})).x(),
              0.0, 1e-12);
}

TEST(MotionLimits, UnequalWheelLimitsScaleTheTorquesAndKeepTheSpeedBetweenNowAndTheLimit) {
  // A clip of one wheel alone would turn the torque sum around: (0.01, 0.1) limited to 0.5 m/s
  // from 0.45 m/s needs a smaller sum with the same difference, i.e. a right torque far below
  // -0.01; clipped, the sum would be positive again and the robot would end at 1.29 m/s.
  const plant::Parameters p;
  const MotionLimits limits;  // 0.5 m/s
  plant::TorqueLimits wheels;
  wheels.max_abs_right_Nm = 0.01;
  wheels.max_abs_left_Nm = 0.1;
  const Eigen::Vector2d v(0.45, 0.0);
  const Torques out = limit_motion(limits, p, kTs, v, {0.01, 0.1}, wheels);
  EXPECT_LE(std::abs(out.x()), 0.01 + 1e-15);
  EXPECT_LE(std::abs(out.y()), 0.1 + 1e-15);
  const Eigen::Vector2d end = end_velocity(p, v, out);
  EXPECT_LE(end.x(), 0.5 + 1e-12);
  EXPECT_GE(end.x(), 0.45 - 1e-12);
  EXPECT_GE(end.y(), 0.0);  // still turning the way it was asked to
  EXPECT_LE(end.y(), limits.max_angular_speed_radps);
}

TEST(MotionLimits, RandomTorquesAndVelocitiesKeepEveryLimitOrTheWheelLimitsWin) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const plant::Parameters p;
  for (int trial = 0; trial < 2000; ++trial) {
    MotionLimits limits;
    limits.max_speed_mps = 0.05 + std::abs(u(rng));
    limits.max_reverse_speed_mps = std::abs(u(rng)) * 0.5;
    limits.max_angular_speed_radps = 0.1 + 3.0 * std::abs(u(rng));
    const Eigen::Vector2d v(0.6 * u(rng), 2.0 * u(rng));
    const Torques tau(0.3 * u(rng), 0.3 * u(rng));
    plant::TorqueLimits wheels;
    const bool with_wheels = trial % 3 == 0;
    if (with_wheels)
      wheels.max_abs_right_Nm = wheels.max_abs_left_Nm = 0.01 + 0.1 * std::abs(u(rng));
    const Torques out = limit_motion(limits, p, kTs, v, tau, wheels);
    ASSERT_TRUE(out.allFinite());
    ASSERT_LE(std::abs(out.x()), wheels.max_abs_right_Nm + 1e-15);
    ASSERT_LE(std::abs(out.y()), wheels.max_abs_left_Nm + 1e-15);
    const Eigen::Vector2d end = end_velocity(p, v, out);
    // Within the limits; with wheel limits, at least no further out than the robot is now (they
    // may not leave the torque to come back).
    const double high = with_wheels ? std::max(limits.max_speed_mps, v.x()) : limits.max_speed_mps;
    const double low = with_wheels ? std::min(-limits.max_reverse_speed_mps, v.x())
                                   : -limits.max_reverse_speed_mps;
    const double turn = with_wheels ? std::max(limits.max_angular_speed_radps, std::abs(v.y()))
                                    : limits.max_angular_speed_radps;
    ASSERT_LE(end.x(), high + 1e-12) << trial;
    ASSERT_GE(end.x(), low - 1e-12) << trial;
    ASSERT_LE(std::abs(end.y()), turn + 1e-12) << trial;
    if (with_wheels) continue;
    // Only what breaks a limit changes: a velocity inside stays what the torques asked for.
    const Eigen::Vector2d asked = end_velocity(p, v, tau);
    if (asked.x() <= limits.max_speed_mps && asked.x() >= -limits.max_reverse_speed_mps) {
      ASSERT_NEAR(end.x(), asked.x(), 1e-12) << trial;
    }
    if (std::abs(asked.y()) <= limits.max_angular_speed_radps) {
      ASSERT_NEAR(end.y(), asked.y(), 1e-12) << trial;
    }
  }
}

TEST(MotionLimits, SettingsAreValidated) {
  MotionLimits limits;
  EXPECT_NO_THROW(limits.validate());
  EXPECT_NO_THROW(MotionLimits::none().validate());
  limits.max_speed_mps = 0.0;
  EXPECT_THROW(limits.validate(), std::invalid_argument);
  limits = {};
  limits.max_reverse_speed_mps = -0.1;
  EXPECT_THROW(limits.validate(), std::invalid_argument);
  limits = {};
  limits.max_angular_speed_radps = std::nan("");
  EXPECT_THROW(limits.validate(), std::invalid_argument);
}

}  // namespace
