// The pose sensor: whole-sample delay, seeded Gaussian noise, validation.
#include "anpc/plant/sensor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "anpc_test/eigen_assert.hpp"

namespace {
using anpc::Pose;
using anpc::plant::PoseSensor;
using anpc::plant::SensorSettings;

Pose pose_of_sample(int k) { return {0.1 * k, -0.05 * k * k, 0.01 * k}; }

TEST(PoseSensor, NoNoiseNoDelayIsTheTruePose) {
  PoseSensor sensor({});
  for (int k = 0; k < 5; ++k) {
    EXPECT_MATRIX_NEAR(sensor.measure(pose_of_sample(k)), pose_of_sample(k), 0.0);
  }
}

TEST(PoseSensor, DelayReturnsThePoseOfDSamplesEarlier) {
  for (int delay : {1, 2, 5}) {
    SCOPED_TRACE(delay);
    PoseSensor sensor({.delay_samples = delay});
    const Pose initial(0.75, -0.25, 1.5);
    sensor.reset(initial);
    for (int k = 0; k < 20; ++k) {
      const Pose measured = sensor.measure(pose_of_sample(k));
      const Pose expected = k < delay ? initial : pose_of_sample(k - delay);
      EXPECT_MATRIX_NEAR(measured, expected, 0.0) << "sample " << k;
    }
    // reset() starts over with the new initial pose.
    sensor.reset(Pose::Zero());
    EXPECT_MATRIX_NEAR(sensor.measure(pose_of_sample(3)), Pose::Zero(), 0.0);
  }
}

std::vector<Pose> draws(PoseSensor& sensor, int n, const Pose& truth) {
  std::vector<Pose> out;
  out.reserve(n);
  for (int i = 0; i < n; ++i) out.push_back(sensor.measure(truth));
  return out;
}

TEST(PoseSensor, NoiseIsSeeded) {
  const SensorSettings s{.noise_std_position_m = 0.01, .noise_std_heading_rad = 0.02, .seed = 42};
  PoseSensor a(s), b(s);
  SensorSettings other = s;
  other.seed = 43;
  PoseSensor c(other);
  const Pose truth(1, 2, 3);
  const auto da = draws(a, 100, truth);
  const auto db = draws(b, 100, truth);
  const auto dc = draws(c, 100, truth);
  int differing = 0;
  for (int i = 0; i < 100; ++i) {
    EXPECT_MATRIX_NEAR(da[i], db[i], 0.0);
    if ((da[i] - dc[i]).cwiseAbs().minCoeff() > 0.0) ++differing;
  }
  EXPECT_EQ(differing, 100);
  // reset() re-seeds: the sequence starts over.
  a.reset(Pose::Zero());
  EXPECT_MATRIX_NEAR(a.measure(truth), da[0], 0.0);
}

TEST(PoseSensor, NoiseHasTheConfiguredStandardDeviation) {
  const double sp = 0.02, sh = 0.005;
  PoseSensor sensor({.noise_std_position_m = sp, .noise_std_heading_rad = sh, .seed = 7});
  const Pose truth(0.5, -0.3, 2.0);
  constexpr int n = 20000;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum_sq = Eigen::Vector3d::Zero();
  double sum_xy = 0.0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d e = sensor.measure(truth) - truth;
    sum += e;
    sum_sq += e.cwiseAbs2();
    sum_xy += e.x() * e.y();
  }
  const Eigen::Vector3d mean = sum / n;
  const Eigen::Vector3d std_dev = (sum_sq / n - mean.cwiseAbs2()).cwiseSqrt();
  // Standard error of a sample standard deviation: sigma / sqrt(2 n) = 0.5 % here; allow 3 %.
  EXPECT_NEAR(std_dev.x(), sp, 0.03 * sp);
  EXPECT_NEAR(std_dev.y(), sp, 0.03 * sp);
  EXPECT_NEAR(std_dev.z(), sh, 0.03 * sh);
  // Means within 4 standard errors of zero, axes uncorrelated.
  EXPECT_LT(std::abs(mean.x()), 4 * sp / std::sqrt(n));
  EXPECT_LT(std::abs(mean.y()), 4 * sp / std::sqrt(n));
  EXPECT_LT(std::abs(mean.z()), 4 * sh / std::sqrt(n));
  EXPECT_LT(std::abs(sum_xy / n) / (sp * sp), 4 / std::sqrt(n));
}

TEST(PoseSensor, PositionNoiseOnlyLeavesTheHeadingExact) {
  PoseSensor sensor({.noise_std_position_m = 0.01});
  const Pose truth(0.5, -0.3, 2.0);
  for (int i = 0; i < 10; ++i) {
    const Pose m = sensor.measure(truth);
    EXPECT_EQ(m.z(), truth.z());
    EXPECT_NE(m.x(), truth.x());
  }
}

TEST(PoseSensor, RejectsBadSettings) {
  EXPECT_THROW(PoseSensor({.noise_std_position_m = -0.1}), std::invalid_argument);
  EXPECT_THROW(PoseSensor({.noise_std_position_m = std::nan("")}), std::invalid_argument);
  EXPECT_THROW(PoseSensor({.noise_std_heading_rad = -1e-3}), std::invalid_argument);
  EXPECT_THROW(PoseSensor({.noise_std_heading_rad = INFINITY}), std::invalid_argument);
  EXPECT_THROW(PoseSensor({.delay_samples = -1}), std::invalid_argument);
  EXPECT_THROW(PoseSensor({.delay_samples = 1001}), std::invalid_argument);
  EXPECT_NO_THROW(PoseSensor({.delay_samples = 1000}));
}

}  // namespace
