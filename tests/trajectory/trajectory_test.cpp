// Reference trajectories (eqs. 77-79, docs/paper-notes.md sec. 2): positions, continuous headings,
// the sampled trajectory and its validation.
#include "anpc/trajectory/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "anpc_test/eigen_assert.hpp"

namespace {
using anpc::Pose;
using anpc::wrap_angle;
using namespace anpc::trajectory;
constexpr double kPi = std::numbers::pi;

// Eqs. 77-78 written out here, with their time derivatives.
constexpr double kW = 2 * kPi / 50;
Eigen::Vector2d lemniscate_position(double t) {
  return {0.75 + 0.75 * std::sin(kW * t), std::sin(2 * kW * t)};
}
Eigen::Vector2d lemniscate_velocity(double t) {
  return {0.75 * kW * std::cos(kW * t), 2 * kW * std::cos(2 * kW * t)};
}

// Checks over a dense grid that theta(t) is the direction of travel (mod 2 pi) and continuous.
void expect_heading_along_velocity_and_continuous(const Trajectory& traj,
                                                  Eigen::Vector2d (*velocity)(double),
                                                  double t_begin, double t_end, double dt) {
  double previous = traj.pose(t_begin).z();
  double worst_direction = 0.0, worst_jump = 0.0;
  for (double t = t_begin; t <= t_end; t += dt) {
    const Pose p = traj.pose(t);
    const Eigen::Vector2d v = velocity(t);
    worst_direction =
        std::max(worst_direction, std::abs(wrap_angle(p.z() - std::atan2(v.y(), v.x()))));
    worst_jump = std::max(worst_jump, std::abs(p.z() - previous));
    previous = p.z();
  }
  EXPECT_LT(worst_direction, 1e-12);
  EXPECT_LT(worst_jump, 10 * dt);  // the heading turns at well under 10 rad/s
}

TEST(Lemniscate, PositionsAreEquations77And78) {
  const Lemniscate lemniscate;
  for (double t = -30; t <= 130; t += 0.37) {
    const Pose p = lemniscate.pose(t);
    EXPECT_MATRIX_NEAR(p.head<2>(), lemniscate_position(t), 1e-15) << "t = " << t;
  }
  EXPECT_EQ(lemniscate.lap_s(), 50.0);
  EXPECT_EQ(lemniscate.name(), "lemniscate");
  EXPECT_MATRIX_NEAR(Lemniscate::paper_initial_pose(), Pose(0.75, -0.25, kPi / 2), 0.0);
}

TEST(Lemniscate, HeadingIsTheDirectionOfTravelAndContinuous) {
  const Lemniscate lemniscate;
  expect_heading_along_velocity_and_continuous(lemniscate, lemniscate_velocity, -50.0, 150.0, 1e-3);
  // A figure eight turns as much one way as the other: no heading gained per lap.
  for (double t : {0.0, 3.1, 12.5, 37.5, 44.0}) {
    EXPECT_NEAR(lemniscate.pose(t + 50).z(), lemniscate.pose(t).z(), 1e-12);
    EXPECT_NEAR(lemniscate.pose(t + 150).z(), lemniscate.pose(t).z(), 1e-12);
  }
  // At t = 0 the robot heads along (0.75 w, 2 w).
  EXPECT_NEAR(lemniscate.pose(0).z(), std::atan2(2.0, 0.75), 1e-15);
}

TEST(Lemniscate, SettingsScaleTheCurve) {
  const Lemniscate big(
      {.center_x_m = 1, .center_y_m = 2, .amplitude_x_m = 2, .amplitude_y_m = 3, .period_s = 20});
  const double t = 3.3, w = 2 * kPi / 20;
  EXPECT_MATRIX_NEAR(big.pose(t).head<2>(),
                     Eigen::Vector2d(1 + 2 * std::sin(w * t), 2 + 3 * std::sin(2 * w * t)), 1e-15);
  EXPECT_EQ(big.lap_s(), 20.0);
  EXPECT_THROW(Lemniscate({.period_s = 0}), std::invalid_argument);
  EXPECT_THROW(Lemniscate({.period_s = std::nan("")}), std::invalid_argument);
}

Eigen::Vector2d circle_velocity(double t) {
  const double w = 2 * kPi / 60, a = -kPi / 2 + w * t;
  return {-w * std::sin(a), w * std::cos(a)};
}

TEST(Circle, PositionHeadingAndOneTurnPerLap) {
  const Circle circle;
  EXPECT_MATRIX_NEAR(circle.pose(0), Pose(0, -1, 0), 1e-15);
  EXPECT_MATRIX_NEAR(circle.pose(15), Pose(1, 0, kPi / 2), 1e-14);
  EXPECT_MATRIX_NEAR(circle.pose(30), Pose(0, 1, kPi), 1e-14);
  expect_heading_along_velocity_and_continuous(circle, circle_velocity, -60.0, 180.0, 1e-3);
  for (double t : {-20.0, 0.0, 7.0, 59.9}) {
    EXPECT_NEAR(circle.pose(t + 60).z() - circle.pose(t).z(), 2 * kPi, 1e-12);
    EXPECT_NEAR(circle.pose(t + 180).z() - circle.pose(t).z(), 6 * kPi, 1e-12);
    // On a circle the heading grows at the angular rate: theta(t) = 2 pi t / 60.
    EXPECT_NEAR(circle.pose(t).z(), 2 * kPi * t / 60, 1e-12);
  }
  EXPECT_THROW(Circle({.radius_m = 0}), std::invalid_argument);
  EXPECT_THROW(Circle({.period_s = -1}), std::invalid_argument);
}

TEST(Square, CornersAndHeadings) {
  const Square square;
  EXPECT_EQ(square.lap_s(), 80.0);
  const double corners[][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0, 0}, {1, 0}};
  for (int i = 0; i < 6; ++i) {
    const Pose p = square.pose(20.0 * i);
    EXPECT_NEAR(p.x(), corners[i][0], 1e-12) << "corner " << i;
    EXPECT_NEAR(p.y(), corners[i][1], 1e-12) << "corner " << i;
  }
  // Constant heading along each side, +pi/2 per side, still increasing on the second lap.
  for (int side = 0; side < 8; ++side) {
    for (double along : {0.5, 5.0, 10.0, 19.5}) {
      const double t = 20.0 * side + along;
      EXPECT_NEAR(square.pose(t).z(), side * kPi / 2, 1e-15) << "t = " << t;
    }
  }
  // Midpoints of the sides.
  EXPECT_MATRIX_NEAR(square.pose(10), Pose(0.5, 0, 0), 1e-12);
  EXPECT_MATRIX_NEAR(square.pose(30), Pose(1, 0.5, kPi / 2), 1e-12);
  EXPECT_MATRIX_NEAR(square.pose(50), Pose(0.5, 1, kPi), 1e-12);
  EXPECT_MATRIX_NEAR(square.pose(70), Pose(0, 0.5, 3 * kPi / 2), 1e-12);
  EXPECT_MATRIX_NEAR(square.pose(90), Pose(0.5, 0, 2 * kPi), 1e-12);
  // The position is continuous at the speed 0.05 m/s; the heading never decreases.
  double previous_heading = square.pose(0).z();
  Eigen::Vector2d previous = square.pose(0).head<2>();
  for (double t = 0.01; t < 170; t += 0.01) {
    const Pose p = square.pose(t);
    EXPECT_LE((p.head<2>() - previous).norm(), 0.05 * 0.01 * (1 + 1e-6)) << "t = " << t;
    EXPECT_GE(p.z(), previous_heading);
    previous = p.head<2>();
    previous_heading = p.z();
  }
  EXPECT_MATRIX_NEAR(Square::paper_initial_pose(), Pose(0, -0.1, 0), 0.0);
}

TEST(Square, SettingsMoveAndScaleIt) {
  const Square square({.origin_x_m = -1, .origin_y_m = 2, .side_m = 2, .speed_mps = 0.5});
  EXPECT_EQ(square.lap_s(), 16.0);
  EXPECT_MATRIX_NEAR(square.pose(4), Pose(1, 2, kPi / 2), 1e-12);
  EXPECT_MATRIX_NEAR(square.pose(9), Pose(0.5, 4, kPi), 1e-12);
  EXPECT_THROW(Square({.side_m = 0}), std::invalid_argument);
  EXPECT_THROW(Square({.speed_mps = -0.1}), std::invalid_argument);
}

TEST(Line, ConstantSpeedAlongItsHeading) {
  const Line line(
      {.start_x_m = 1, .start_y_m = -1, .heading_rad = 0.4, .speed_mps = 0.2, .length_m = 3});
  EXPECT_EQ(line.lap_s(), 15.0);
  for (double t : {0.0, 1.0, 7.5, 15.0, 20.0}) {
    EXPECT_MATRIX_NEAR(line.pose(t),
                       Pose(1 + 0.2 * t * std::cos(0.4), -1 + 0.2 * t * std::sin(0.4), 0.4), 1e-15);
  }
  EXPECT_THROW(Line({.speed_mps = 0}), std::invalid_argument);
  EXPECT_THROW(Line({.length_m = -1}), std::invalid_argument);
}

struct Columns {
  std::vector<double> t, x, y, theta;
};

Columns sample_lemniscate(double dt, double t_end) {
  Columns c;
  for (int i = 0; i * dt <= t_end + 1e-9; ++i) {
    const double t = i * dt;
    const Eigen::Vector2d p = lemniscate_position(t);
    const Eigen::Vector2d v = lemniscate_velocity(t);
    c.t.push_back(t);
    c.x.push_back(p.x());
    c.y.push_back(p.y());
    c.theta.push_back(std::atan2(v.y(), v.x()));  // wrapped on purpose
  }
  return c;
}

TEST(Sampled, ReproducesALemniscateSampledEvery50ms) {
  const double dt = 0.05, t_end = 100.0;
  const Columns c = sample_lemniscate(dt, t_end);
  const Lemniscate lemniscate;
  const Sampled without_theta(c.t, c.x, c.y);
  const Sampled with_theta(c.t, c.x, c.y, c.theta, "lemniscate file");
  EXPECT_EQ(with_theta.name(), "lemniscate file");
  EXPECT_EQ(without_theta.name(), "file");
  EXPECT_NEAR(without_theta.lap_s(), t_end, 1e-9);
  double worst_position = 0.0, worst_heading_derived = 0.0, worst_heading_given = 0.0;
  for (double t = 0.0; t <= t_end; t += 0.0173) {  // mostly off the grid
    const Pose exact = lemniscate.pose(t);
    const Pose a = without_theta.pose(t);
    const Pose b = with_theta.pose(t);
    worst_position = std::max(worst_position, (a.head<2>() - exact.head<2>()).norm());
    worst_heading_derived = std::max(worst_heading_derived, std::abs(a.z() - exact.z()));
    worst_heading_given = std::max(worst_heading_given, std::abs(b.z() - exact.z()));
    EXPECT_EQ(a.head<2>(), b.head<2>());
  }
  // Linear interpolation: |error| <= dt^2 / 8 max|p''| = 2.0e-5 m and dt^2 / 8 max|theta''|
  // = 1.9e-4 rad (measured 1.99e-5 m, 1.98e-4 rad derived, 1.90e-4 rad given). The headings
  // are unwrapped, so they follow the lemniscate's continuous heading, not the wrapped samples.
  EXPECT_LT(worst_position, 2.5e-5);
  EXPECT_LT(worst_heading_given, 2.5e-4);
  EXPECT_LT(worst_heading_derived, 2.5e-4);
  // On the grid the positions are the samples themselves.
  EXPECT_MATRIX_NEAR(without_theta.pose(c.t[123]).head<2>(), Eigen::Vector2d(c.x[123], c.y[123]),
                     0.0);
}

TEST(Sampled, HoldsItsEnds) {
  const Sampled s({0, 1, 2}, {0, 1, 1}, {0, 0, 1});
  EXPECT_MATRIX_NEAR(s.pose(-3), s.pose(0), 0.0);
  EXPECT_MATRIX_NEAR(s.pose(5), s.pose(2), 0.0);
  EXPECT_MATRIX_NEAR(s.pose(0).head<2>(), Eigen::Vector2d(0, 0), 0.0);
  EXPECT_MATRIX_NEAR(s.pose(2).head<2>(), Eigen::Vector2d(1, 1), 0.0);
  EXPECT_MATRIX_NEAR(s.pose(0.5), Pose(0.5, 0, 0.5 * (0 + kPi / 4)), 1e-15);
}

TEST(Sampled, StationaryStartTakesTheFirstHeading) {
  const Sampled s({0, 1, 2, 3}, {0, 0, 0, 0}, {0, 0, 1, 2});
  EXPECT_NEAR(s.pose(0).z(), kPi / 2, 1e-15);
  EXPECT_NEAR(s.pose(3).z(), kPi / 2, 1e-15);
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no exception";
}

TEST(Sampled, RejectsBadInput) {
  const double nan = std::nan("");
  using V = std::vector<double>;
  EXPECT_THROW(Sampled(V{0, 1, 1}, V{0, 1, 2}, V{0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(Sampled(V{0, 2, 1}, V{0, 1, 2}, V{0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(Sampled(V{0, nan, 2}, V{0, 1, 2}, V{0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(Sampled(V{0, 1, 2}, V{0, nan, 2}, V{0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(Sampled(V{0, 1, 2}, V{0, 1, 2}, V{0, 0, INFINITY}), std::invalid_argument);
  EXPECT_THROW(Sampled(V{0, 1, 2}, V{0, 1, 2}, V{0, 0, 0}, V{0, nan, 0}), std::invalid_argument);
  EXPECT_THROW(Sampled(V{0, 1, 2}, V{0, 1}, V{0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(Sampled(V{0, 1, 2}, V{0, 1, 2}, V{0, 0}), std::invalid_argument);
  EXPECT_THROW(Sampled(V{0, 1, 2}, V{0, 1, 2}, V{0, 0, 0}, V{0, 0}), std::invalid_argument);
  EXPECT_THROW(Sampled(V{0}, V{0}, V{0}), std::invalid_argument);
  EXPECT_THROW(Sampled(V{}, V{}, V{}), std::invalid_argument);
  // The message names the offending sample (1-based).
  EXPECT_NE(message_of([&] {
              Sampled(V{0, 1, 1, 2}, V{0, 1, 2, 3}, V{0, 0, 0, 0});
            }).find("sample 3"),
            std::string::npos);
  EXPECT_NE(message_of([&] {
              Sampled(V{0, 1, 2, 3}, V{0, 1, nan, 3}, V{0, 0, 0, 0});
            }).find("sample 3"),
            std::string::npos);
}

TEST(Trajectory, SampleFillsTheWindow) {
  const Lemniscate lemniscate;
  const Square square;
  std::vector<Pose> window(7, Pose::Constant(std::nan("")));
  for (const Trajectory* traj :
       {static_cast<const Trajectory*>(&lemniscate), static_cast<const Trajectory*>(&square)}) {
    traj->sample(12.3, 0.5, window);
    for (std::size_t i = 0; i < window.size(); ++i) {
      EXPECT_MATRIX_NEAR(window[i], traj->pose(12.3 + 0.5 * static_cast<double>(i)), 0.0);
    }
  }
}

// The windows of consecutive samples on the grid j ts share their poses to the last bit (at a
// sample time that is not a binary fraction, where t0 + i ts would not).
TEST(Trajectory, ConsecutiveWindowsShareTheirPoses) {
  const Lemniscate lemniscate;
  constexpr double ts = 0.05;
  std::vector<Pose> window(7), next(7);
  for (long k = 0; k < 200; ++k) {
    lemniscate.sample_window(k, ts, window);
    lemniscate.sample_window(k + 1, ts, next);
    for (std::size_t i = 0; i + 1 < window.size(); ++i) {
      ASSERT_EQ(next[i], window[i + 1]) << "k " << k << ", i " << i;
    }
    EXPECT_EQ(window[0], lemniscate.pose(static_cast<double>(k) * ts));
  }
}

}  // namespace
