// The chord/arc ratios against their exact values in long double, on both sides of the series
// cut-off; the arc velocity on circular arcs; the torque <-> acceleration maps against eqs. 8-9.
#include "anpc/plant/kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "anpc/plant/robot.hpp"
#include "anpc_test/eigen_assert.hpp"

namespace {
using anpc::Pose;
using anpc::Torques;
using namespace anpc::plant;

// Half angles from 1e-8 to 1 rad, 40 a decade, and their negatives: the cut-off lies inside.
std::vector<double> angles() {
  std::vector<double> out;
  for (int i = 0; i <= 320; ++i) {
    const double a = std::pow(10.0, -8.0 + i / 40.0);
    out.push_back(a);
    out.push_back(-a);
  }
  out.push_back(kArcSeriesBelow);
  out.push_back(std::nextafter(kArcSeriesBelow, 0.0));
  return out;
}

// d/da sin(a) / a = sum_{n >= 1} (-1)^n 2n a^(2n-1) / (2n+1)!, summed in long double (|a| <= 1).
long double exact_chord_per_arc_derivative(long double a) {
  long double sum = 0.0L, power = 1.0L / a, factorial = 1.0L;
  for (int n = 1; n < 20; ++n) {
    power *= a * a;
    factorial *= (2 * n) * (2 * n + 1);
    sum += (n % 2 == 1 ? -1.0L : 1.0L) * 2 * n * power / factorial;
  }
  return sum;
}

double relative_error(double value, long double exact) {
  return static_cast<double>(std::fabs((static_cast<long double>(value) - exact) / exact));
}

TEST(Kinematics, ChordArcRatiosAreExactToRoundingOnBothSidesOfTheCutOff) {
  // The ratios: a few units in the last place everywhere (the exact formulas' own rounding is
  // 2.2e-16 at most; each series is below it under the cut-off).
  constexpr double kRounding = 3.5e-16;
  for (const double a : angles()) {
    const long double al = a;
    EXPECT_LE(relative_error(chord_per_arc(a), std::sin(al) / al), kRounding) << a;
    EXPECT_LE(relative_error(arc_per_chord(a), al / std::sin(al)), kRounding) << a;
  }
  // The derivative: under the cut-off its series is as accurate as the ratios; above it the
  // exact formula cancels (3 eps / a^2, 2.7e-15 at the cut-off).
  for (const double a : angles()) {
    const long double exact = exact_chord_per_arc_derivative(a);
    const double tolerance = std::abs(a) < kArcSeriesBelow ? kRounding : 3.5e-15;
    EXPECT_LE(relative_error(chord_per_arc_derivative(a), exact), tolerance) << a;
  }
}

TEST(Kinematics, TheSeriesMeetsTheExactFormulaAtTheCutOff) {
  const double below = std::nextafter(kArcSeriesBelow, 0.0);
  const double above = kArcSeriesBelow;
  EXPECT_NEAR(chord_per_arc(below), std::sin(above) / above, 4e-16);
  EXPECT_NEAR(arc_per_chord(below), above / std::sin(above), 4e-16);
  const double d_exact = (above * std::cos(above) - std::sin(above)) / (above * above);
  EXPECT_NEAR(chord_per_arc_derivative(below), d_exact, 4e-15 * std::abs(d_exact));
}

// A robot on a circle of radius R turning by phi in ts: speed R phi / ts, turn rate phi / ts.
TEST(Kinematics, ArcVelocityIsTheSpeedAlongACircularArc) {
  const double ts = 0.5;
  for (const double radius : {0.3, -2.0, 50.0}) {
    for (const double phi : {1e-7, 1e-4, 3e-4, 0.1, 1.0, 3.0}) {
      const double heading = 0.7;
      const Pose from(1.0, -2.0, heading);
      // The centre is at distance R to the left of the heading; the pose turns about it.
      const double cx = from.x() - radius * std::sin(heading);
      const double cy = from.y() + radius * std::cos(heading);
      const double turn = radius > 0 ? phi : -phi;  // forward motion turns with the curvature sign
      const Pose to(cx + radius * std::sin(heading + turn), cy - radius * std::cos(heading + turn),
                    heading + turn);
      const Eigen::Vector2d v = arc_velocity(from, to, ts);
      EXPECT_NEAR(v.x(), std::abs(radius) * phi / ts, 1e-13 * std::abs(radius) + 1e-15)
          << radius << " " << phi;
      EXPECT_NEAR(v.y(), turn / ts, 1e-14) << radius << " " << phi;
      // Driven backwards, the speed changes sign and the turn too.
      const Eigen::Vector2d back = arc_velocity(to, from, ts);
      EXPECT_NEAR(back.x(), -v.x(), 1e-13 * std::abs(radius) + 1e-15);
      EXPECT_NEAR(back.y(), -v.y(), 1e-14);
    }
  }
}

TEST(Kinematics, ArcVelocityTakesTheShortWayRoundAHeadingThatJumpsByTwoPi) {
  const double two_pi = 2.0 * std::numbers::pi;
  const Pose from(0.0, 0.0, std::numbers::pi - 0.05);
  const Pose to(-0.1, 0.001, std::numbers::pi + 0.05);
  const Pose wrapped(to.x(), to.y(), to.z() - two_pi);  // the same pose, heading in (-pi, pi]
  const Eigen::Vector2d continuous = arc_velocity(from, to, 0.5);
  EXPECT_NEAR(continuous.y(), 0.1 / 0.5, 1e-14);
  EXPECT_MATRIX_NEAR(arc_velocity(from, wrapped, 0.5), continuous, 1e-13);
}

TEST(Kinematics, TorqueAndAccelerationMapsAreEachOthersInverse) {
  const Parameters p;
  const Torques turn = torques_for_accelerations(p, {0.0, 1.0});
  EXPECT_GT(turn.y(), turn.x());  // tau_L > tau_R for omega_dot > 0 (eq. 9)
  EXPECT_NEAR(turn.x() + turn.y(), 0.0, 1e-15);
  EXPECT_NEAR(turn.y() - turn.x(), 1.0 / p.angular_gain(), 1e-15);
  const Torques straight = torques_for_accelerations(p, {1.0, 0.0});
  EXPECT_NEAR(straight.x(), straight.y(), 1e-15);
  EXPECT_NEAR(straight.sum(), 1.0 / p.linear_gain(), 1e-15);
  // The plant's own derivative (eqs. 8-9) agrees with both maps.
  const Eigen::Vector2d a(0.3, -0.7);
  const Torques tau = torques_for_accelerations(p, a);
  const auto d = state_derivative(p, Disturbance::none(), {}, 0.0, tau);
  EXPECT_NEAR(d(3), a.x(), 1e-12);
  EXPECT_NEAR(d(4), a.y(), 1e-12);
  EXPECT_MATRIX_NEAR(accelerations_for_torques(p, tau), a, 1e-14);
  const Torques other(0.02, -0.015);
  EXPECT_MATRIX_NEAR(torques_for_accelerations(p, accelerations_for_torques(p, other)), other,
                     1e-16);
}

}  // namespace
