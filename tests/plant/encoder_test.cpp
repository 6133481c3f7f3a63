// The wheel encoders: the plant's wheel angles against closed forms (a straight run and a turn on
// the spot), the sensor's reading as quantised counts over the sample, its exact value without
// quantisation, its seeded noise, and lost poses (dropout).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "anpc/plant/robot.hpp"
#include "anpc/plant/sensor.hpp"
#include "anpc_test/eigen_assert.hpp"
#include "torque_sequence.hpp"

namespace {
using anpc::PlantState;
using anpc::Pose;
using anpc::Torques;
using anpc::plant::Measurement;
using anpc::plant::Parameters;
using anpc::plant::PoseSensor;
using anpc::plant::Robot;
using anpc::plant::SensorSettings;

constexpr double kPi = std::numbers::pi;
constexpr double kTs = 0.5;

SensorSettings with_encoders(double noise_std_radps, int counts_per_revolution) {
  SensorSettings s;
  s.encoders = {.enabled = true,
                .noise_std_radps = noise_std_radps,
                .counts_per_revolution = counts_per_revolution};
  return s;
}

// Equal torques from rest drive straight: both wheels turn by the distance over r, with the
// distance a t^2 / 2 and a = (tau_R + tau_L) / (M r).
TEST(WheelAngles, StraightRunFromRestIsTheDistanceOverTheRadius) {
  const Parameters p;
  Robot robot(Robot::Settings{});
  robot.reset({0.2, -0.1, 0.7, 0.0, 0.0});
  const Torques tau(0.003, 0.003);
  const double a = (tau.x() + tau.y()) / (p.mass_kg * p.wheel_radius_m);
  for (int k = 1; k <= 20; ++k) {
    robot.step(tau, kTs);
    const double t = k * kTs;
    const double expected = a * t * t / 2.0 / p.wheel_radius_m;
    const PlantState& s = robot.state();
    EXPECT_NEAR(s.wheel_angle_right_rad, expected, 1e-12 * expected) << "sample " << k;
    EXPECT_NEAR(s.wheel_angle_left_rad, expected, 1e-12 * expected) << "sample " << k;
    EXPECT_EQ(s.theta_rad, 0.7);
  }
}

// Opposite torques (tau_L = -tau_R) turn on the spot: the wheels turn opposite ways by
// -/+ (L / 2) theta / r, with theta = alpha t^2 / 2 and alpha = L (tau_L - tau_R) / (2 r I).
TEST(WheelAngles, TurnOnTheSpotTurnsTheWheelsOppositeWays) {
  const Parameters p;
  Robot robot(Robot::Settings{});
  robot.reset({0.2, -0.1, 0.3, 0.0, 0.0});
  const Torques tau(-0.02, 0.02);
  const double alpha =
      p.axle_length_m * (tau.y() - tau.x()) / (2.0 * p.wheel_radius_m * p.inertia_kgm2);
  for (int k = 1; k <= 20; ++k) {
    robot.step(tau, kTs);
    const double t = k * kTs;
    const double theta = alpha * t * t / 2.0;
    const double expected = 0.5 * p.axle_length_m * theta / p.wheel_radius_m;
    const PlantState& s = robot.state();
    EXPECT_NEAR(s.theta_rad - 0.3, theta, 1e-12 * theta) << "sample " << k;
    EXPECT_NEAR(s.wheel_angle_right_rad, -expected, 1e-12 * expected) << "sample " << k;
    EXPECT_NEAR(s.wheel_angle_left_rad, expected, 1e-12 * expected) << "sample " << k;
    EXPECT_EQ(s.v_mps, 0.0);
    EXPECT_NEAR(s.x_m, 0.2, 1e-15);
    EXPECT_NEAR(s.y_m, -0.1, 1e-15);
  }
}

// A run of the undisturbed robot under a varying torque sequence, starting with the wheels at
// `initial`'s angles: the true states before and after each sample and the measurements.
struct EncoderRun {
  std::vector<PlantState> state;  // samples + 1
  std::vector<Measurement> measured;
  std::vector<Torques> torque;
};
EncoderRun run(const SensorSettings& settings, int samples, std::uint64_t seed = 3) {
  Robot robot(Robot::Settings{});
  PlantState initial{0.75, -0.25, 0.4, 0.0, 0.0};
  initial.wheel_angle_right_rad = 12.3;
  initial.wheel_angle_left_rad = -4.56;
  robot.reset(initial);
  PoseSensor sensor(settings);
  sensor.reset(robot.state());
  EncoderRun r;
  r.torque = anpc_test::bounded_prbs_torques(samples, {.seed = seed});
  for (std::size_t k = 0;; ++k) {
    r.state.push_back(robot.state());
    r.measured.push_back(sensor.measure(robot.state(), k == 0 ? 0.0 : kTs));
    if (k == r.torque.size()) break;
    robot.step(r.torque[k], kTs);
  }
  return r;
}

double counts(double angle_rad, int cpr) { return std::floor(angle_rad * cpr / (2.0 * kPi)); }

// With cpr counts per revolution the reading of sample k is the difference of the counts
// floor(phi cpr / 2 pi) at k and k - 1, times 2 pi / (cpr Ts); it is within one count per sample
// of the exact mean wheel speed. At k = 0 the reading is zero.
TEST(Encoders, ReadingIsTheCountsDifferenceOverTheSample) {
  for (const int cpr : {64, 512, 4096}) {
    SCOPED_TRACE(::testing::Message() << "cpr " << cpr);
    const EncoderRun r = run(with_encoders(0.0, cpr), 100);
    ASSERT_TRUE(r.measured[0].has_wheel_speeds);
    EXPECT_MATRIX_NEAR(r.measured[0].wheel_speeds_radps, Eigen::Vector2d::Zero(), 0.0);
    const double one_count = 2.0 * kPi / (cpr * kTs);
    double worst = 0.0;
    for (std::size_t k = 1; k < r.state.size(); ++k) {
      SCOPED_TRACE(::testing::Message() << "sample " << k);
      const PlantState& a = r.state[k - 1];
      const PlantState& b = r.state[k];
      const Eigen::Vector2d expected(
          (counts(b.wheel_angle_right_rad, cpr) - counts(a.wheel_angle_right_rad, cpr)) * one_count,
          (counts(b.wheel_angle_left_rad, cpr) - counts(a.wheel_angle_left_rad, cpr)) * one_count);
      ASSERT_TRUE(r.measured[k].has_wheel_speeds);
      EXPECT_MATRIX_NEAR(r.measured[k].wheel_speeds_radps, expected, 1e-12 * one_count);
      const Eigen::Vector2d exact(b.wheel_angle_right_rad - a.wheel_angle_right_rad,
                                  b.wheel_angle_left_rad - a.wheel_angle_left_rad);
      const double error =
          (r.measured[k].wheel_speeds_radps - exact / kTs).cwiseAbs().maxCoeff() / one_count;
      EXPECT_LT(error, 1.0);
      worst = std::max(worst, error);
    }
    // The quantisation does show (the test would pass vacuously on exact readings otherwise).
    EXPECT_GT(worst, 0.5);
  }
}

// Without quantisation (cpr = 0) the reading is the exact mean wheel speed over the sample: with
// constant accelerations (a_v, a_w), ((v0 + a_v Ts / 2) -/+ (w0 + a_w Ts / 2) L / 2) / r.
TEST(Encoders, UnquantisedReadingIsTheExactMeanWheelSpeed) {
  const Parameters p;
  const EncoderRun r = run(with_encoders(0.0, 0), 100);
  double fastest = 0.0;
  for (std::size_t k = 1; k < r.state.size(); ++k) {
    const PlantState& a = r.state[k - 1];
    const Torques& tau = r.torque[k - 1];
    const double a_v = (tau.x() + tau.y()) / (p.mass_kg * p.wheel_radius_m);
    const double a_w =
        p.axle_length_m * (tau.y() - tau.x()) / (2.0 * p.wheel_radius_m * p.inertia_kgm2);
    const double v_mean = a.v_mps + a_v * kTs / 2.0;
    const double w_mean = a.omega_radps + a_w * kTs / 2.0;
    const Eigen::Vector2d expected((v_mean - w_mean * p.axle_length_m / 2.0) / p.wheel_radius_m,
                                   (v_mean + w_mean * p.axle_length_m / 2.0) / p.wheel_radius_m);
    EXPECT_MATRIX_NEAR(r.measured[k].wheel_speeds_radps, expected, 1e-10) << "sample " << k;
    fastest = std::max(fastest, expected.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(fastest, 5.0);  // the run is not trivially slow
}

// Encoders off: the measurement has no wheel speeds (and they stay zero).
TEST(Encoders, DisabledEncodersGiveNoWheelSpeeds) {
  const EncoderRun r = run(SensorSettings{}, 5);
  for (const Measurement& m : r.measured) {
    EXPECT_FALSE(m.has_wheel_speeds);
    EXPECT_MATRIX_NEAR(m.wheel_speeds_radps, Eigen::Vector2d::Zero(), 0.0);
  }
}

// The noise is seeded: the same seed gives the same readings (and reset() starts the sequence
// over), another seed other readings; it has the configured standard deviation per wheel, zero
// mean and no correlation between the wheels.
TEST(Encoders, NoiseIsSeeded) {
  SensorSettings s = with_encoders(0.2, 512);
  s.noise_std_position_m = 0.01;
  s.seed = 42;
  const EncoderRun a = run(s, 50), b = run(s, 50);
  SensorSettings other = s;
  other.seed = 43;
  const EncoderRun c = run(other, 50);
  int differing = 0;
  for (std::size_t k = 0; k < a.measured.size(); ++k) {
    EXPECT_MATRIX_NEAR(a.measured[k].wheel_speeds_radps, b.measured[k].wheel_speeds_radps, 0.0);
    EXPECT_MATRIX_NEAR(a.measured[k].pose, b.measured[k].pose, 0.0);
    if ((a.measured[k].wheel_speeds_radps - c.measured[k].wheel_speeds_radps)
            .cwiseAbs()
            .minCoeff() > 0.0) {
      ++differing;
    }
  }
  EXPECT_EQ(differing, static_cast<int>(a.measured.size()));

  // Statistics on a robot at rest (the exact reading is zero, so the reading is the noise).
  PoseSensor sensor(with_encoders(0.2, 0));
  PlantState rest;
  sensor.reset(rest);
  constexpr int n = 20000;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero(), sum_sq = Eigen::Vector2d::Zero();
  double sum_rl = 0.0;
  Eigen::Vector2d first = Eigen::Vector2d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d w = sensor.measure(rest, kTs).wheel_speeds_radps;
    if (i == 0) first = w;
    sum += w;
    sum_sq += w.cwiseProduct(w);
    sum_rl += w.x() * w.y();
  }
  const Eigen::Vector2d mean = sum / n;
  const Eigen::Vector2d std = (sum_sq / n - mean.cwiseProduct(mean)).cwiseSqrt();
  EXPECT_LT(mean.cwiseAbs().maxCoeff(), 4.0 * 0.2 / std::sqrt(n));
  EXPECT_NEAR(std.x(), 0.2, 0.2 * 0.03);
  EXPECT_NEAR(std.y(), 0.2, 0.2 * 0.03);
  EXPECT_LT(std::abs(sum_rl / n) / (0.2 * 0.2), 0.04);
  sensor.reset(rest);
  EXPECT_MATRIX_NEAR(sensor.measure(rest, kTs).wheel_speeds_radps, first, 0.0);
}

// The encoders draw from a stream of their own: a sensor with encoders measures the same poses
// as its twin without them (and the same as before encoders existed: x, y, theta from
// mt19937_64(seed)), and its wheel readings do not depend on the pose's noise.
TEST(Encoders, TheEncodersLeaveThePosesDrawsAlone) {
  SensorSettings s = with_encoders(0.1, 0);
  s.noise_std_position_m = 0.01;
  s.noise_std_heading_rad = 0.02;
  s.seed = 17;
  SensorSettings without = s;
  without.encoders = {};
  SensorSettings quiet = s;  // the encoders alone
  quiet.noise_std_position_m = 0.0;
  quiet.noise_std_heading_rad = 0.0;
  PoseSensor sensor(s), twin(without), encoders_only(quiet);
  PlantState rest{0.3, 0.4, 0.5, 0.0, 0.0};
  sensor.reset(rest);
  twin.reset(rest);
  encoders_only.reset(rest);
  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int k = 0; k < 50; ++k) {
    const Measurement m = sensor.measure(rest, kTs);
    Pose pose = rest.pose();
    pose.x() += 0.01 * normal(rng);
    pose.y() += 0.01 * normal(rng);
    pose.z() += 0.02 * normal(rng);
    EXPECT_MATRIX_NEAR(m.pose, pose, 0.0) << "sample " << k;
    EXPECT_MATRIX_NEAR(twin.measure(rest, kTs).pose, pose, 0.0) << "sample " << k;
    EXPECT_MATRIX_NEAR(encoders_only.measure(rest, kTs).wheel_speeds_radps, m.wheel_speeds_radps,
                       0.0)
        << "sample " << k;
  }
}

// Dropout loses a sample's pose (all three entries NaN) at about the set probability; the
// encoders keep reading; the losses are seeded (reset() and a twin give the same ones).
TEST(Encoders, DropoutLosesPosesAtTheSetProbability) {
  SensorSettings lossy = with_encoders(0.1, 512);
  lossy.noise_std_position_m = 0.01;
  lossy.noise_std_heading_rad = 0.02;
  lossy.dropout_probability = 0.2;
  lossy.seed = 5;
  PoseSensor sensor(lossy);
  const PlantState rest{0.3, 0.4, 0.5, 0.0, 0.0};
  sensor.reset(rest);
  constexpr int n = 5000;
  int lost = 0;
  std::vector<Measurement> first;
  for (int k = 0; k < n; ++k) {
    const Measurement m = sensor.measure(rest, kTs);
    if (k < 200) first.push_back(m);
    EXPECT_TRUE(m.has_wheel_speeds);
    EXPECT_TRUE(m.wheel_speeds_radps.allFinite());
    if (!m.pose.allFinite()) {
      ++lost;
      EXPECT_TRUE(std::isnan(m.pose.x()) && std::isnan(m.pose.y()) && std::isnan(m.pose.z()));
    }
  }
  // 0.2 +/- 3.5 standard deviations of the fraction (sqrt(0.16 / 5000) = 0.0057).
  RecordProperty("lost_fraction", std::to_string(static_cast<double>(lost) / n));
  EXPECT_NEAR(static_cast<double>(lost) / n, 0.2, 0.02);
  sensor.reset(rest);
  PoseSensor twin(lossy);
  twin.reset(rest);
  for (std::size_t k = 0; k < first.size(); ++k) {
    const Measurement a = sensor.measure(rest, kTs);
    const Measurement b = twin.measure(rest, kTs);
    EXPECT_EQ(a.pose.allFinite(), first[k].pose.allFinite());
    EXPECT_EQ(b.pose.allFinite(), first[k].pose.allFinite());
    if (first[k].pose.allFinite()) {
      EXPECT_MATRIX_NEAR(a.pose, first[k].pose, 0.0);
      EXPECT_MATRIX_NEAR(b.pose, first[k].pose, 0.0);
    }
  }
}

// Dropout only decides which poses are lost: the poses that arrive carry the noise the same
// sensor without dropout draws, and the encoders read the same, so that a run with dropout
// differs from its lossless twin by the losses alone.
TEST(Encoders, DropoutKeepsTheNoiseDrawsOfTheArrivingPoses) {
  SensorSettings s = with_encoders(0.1, 512);
  s.noise_std_position_m = 0.01;
  s.noise_std_heading_rad = 0.02;
  s.seed = 5;
  SensorSettings lossy = s;
  lossy.dropout_probability = 0.2;
  PoseSensor with_dropout(lossy), without_dropout(s);
  const PlantState rest{0.3, 0.4, 0.5, 0.0, 0.0};
  with_dropout.reset(rest);
  without_dropout.reset(rest);
  constexpr int n = 200;
  int arrived = 0, same_pose = 0, same_wheels = 0;
  for (int k = 0; k < n; ++k) {
    const Measurement m = with_dropout.measure(rest, kTs);
    const Measurement reference = without_dropout.measure(rest, kTs);
    if (m.wheel_speeds_radps == reference.wheel_speeds_radps) ++same_wheels;
    if (!m.pose.allFinite()) continue;
    ++arrived;
    if (m.pose == reference.pose) ++same_pose;
  }
  EXPECT_EQ(same_pose, arrived);
  EXPECT_EQ(same_wheels, n);
}

}  // namespace
