// Fixed-interval smoothing of a logged run (estimation::smooth_poses) and the data the identifier
// learns from behind a real sensor (ident::condition_for_learning): on seeded noisy logs of the
// exact nominal plant, the smoothed poses are much closer to the truth than the measurements and
// than the forward filter; the sizes of a log are checked.
#include "anpc/estimation/smoother.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <limits>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "../plant/torque_sequence.hpp"
#include "anpc/control/nominal_predictor.hpp"
#include "anpc/estimation/state_estimator.hpp"
#include "anpc/ident/data.hpp"
#include "anpc/plant/robot.hpp"
#include "anpc/plant/sensor.hpp"
#include "anpc_test/eigen_assert.hpp"

namespace {
using anpc::PlantState;
using anpc::Pose;
using anpc::Torques;
using anpc::control::NominalPredictor;
using anpc::estimation::EstimatorKind;
using anpc::estimation::EstimatorSettings;
using anpc::estimation::Log;
using anpc::estimation::smooth_poses;
using anpc::estimation::StateEstimator;
namespace plant = anpc::plant;
namespace ident = anpc::ident;

constexpr double kTs = 0.5;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string scientific(double x) {
  std::ostringstream out;
  out << std::scientific << std::setprecision(2) << x;
  return out.str();
}

NominalPredictor nominal_predictor() {
  NominalPredictor::Settings s;
  s.sample_time_s = kTs;
  return NominalPredictor(s);
}

// A run of the undisturbed robot from rest, what its sensor measured and its true poses.
struct Recorded {
  std::vector<Pose> measured, truth;
  std::vector<Torques> torque;
  std::vector<Eigen::Vector2d> wheel_speeds;  // empty without encoders
  [[nodiscard]] Log log() const { return {measured, torque, wheel_speeds}; }
};

plant::SensorSettings noisy_sensor(bool encoders, std::uint64_t seed = 5) {
  plant::SensorSettings s;  // docs/robustness.md's sensor (configs/robustness)
  s.noise_std_position_m = 0.01;
  s.noise_std_heading_rad = 0.02;
  s.encoders = {.enabled = encoders, .noise_std_radps = 0.05, .counts_per_revolution = 512};
  s.seed = seed;
  return s;
}

Recorded record(const plant::SensorSettings& sensor_settings, int samples, std::uint64_t seed) {
  plant::Robot robot(plant::Robot::Settings{});
  robot.reset({0.75, -0.25, 0.4, 0.0, 0.0});
  plant::PoseSensor sensor(sensor_settings);
  sensor.reset(robot.state());
  Recorded r;
  r.torque = anpc_test::bounded_prbs_torques(samples, {.seed = seed});
  for (std::size_t k = 0;; ++k) {
    const plant::Measurement m = sensor.measure(robot.state(), k == 0 ? 0.0 : kTs);
    r.measured.push_back(m.pose);
    if (m.has_wheel_speeds) r.wheel_speeds.push_back(m.wheel_speeds_radps);
    r.truth.push_back(robot.state().pose());
    if (k == r.torque.size()) break;
    r.torque[k] = robot.step(r.torque[k], kTs);
  }
  return r;
}

// RMS of the position error and of the (wrapped) heading error over the finite poses.
struct Rms {
  double position = 0.0, heading = 0.0;
};
Rms rms_error(const std::vector<Pose>& poses, const std::vector<Pose>& truth) {
  double sp = 0.0, sh = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    if (!poses[k].allFinite()) continue;
    const Pose e = anpc::pose_error(truth[k], poses[k]);
    sp += e.head<2>().squaredNorm();
    sh += e.z() * e.z();
    ++n;
  }
  return {std::sqrt(sp / n), std::sqrt(sh / n)};
}

// The forward filter's estimates of the same log (the EKF with the same settings).
std::vector<Pose> filtered_poses(const EstimatorSettings& settings, const Recorded& r) {
  NominalPredictor model = nominal_predictor();
  EstimatorSettings forward = settings;
  forward.kind = EstimatorKind::Ekf;
  StateEstimator filter(forward, model);
  filter.reset(r.measured[0]);
  std::vector<Pose> out;
  for (std::size_t k = 0; k < r.measured.size(); ++k) {
    plant::Measurement m;
    m.pose = r.measured[k];
    if (!r.wheel_speeds.empty() && k > 0) {
      m.has_wheel_speeds = true;
      m.wheel_speeds_radps = r.wheel_speeds[k];
    }
    (void)filter.update(m, k > 0 ? r.torque[k - 1] : Torques::Zero());
    out.push_back(filter.pose());
  }
  return out;
}

// On a seeded noisy log of the exact plant the smoothed poses' RMS error is well below the
// measurement noise and below the forward filter's (which sees only the past), with and without
// encoders, and with lost poses in the log (measured: 0.18 to 0.22 of the raw position error and
// 0.17 to 0.25 of the heading error; 0.59 to 0.74 of the filter's position error, 0.45 to 0.56 of
// its heading error).
TEST(Smoother, SmoothedPosesBeatTheMeasurementsAndTheFilter) {
  for (const bool encoders : {false, true}) {
    for (const bool lossy : {false, true}) {
      SCOPED_TRACE(::testing::Message() << "encoders " << encoders << " lossy " << lossy);
      const plant::SensorSettings sensor = noisy_sensor(encoders);
      Recorded r = record(sensor, 200, 3);
      if (lossy) {
        for (const std::size_t k : {40, 41, 42, 120, 199}) r.measured[k].setConstant(kNaN);
      }
      const EstimatorSettings settings =
          EstimatorSettings::from_sensor(sensor, kTs, plant::Parameters{});
      NominalPredictor model = nominal_predictor();
      const std::vector<Pose> smoothed = smooth_poses(model, settings, r.log());
      ASSERT_EQ(smoothed.size(), r.measured.size());
      for (const Pose& p : smoothed) ASSERT_TRUE(p.allFinite());
      const Rms raw = rms_error(r.measured, r.truth);
      const Rms filtered = rms_error(filtered_poses(settings, r), r.truth);
      const Rms smooth = rms_error(smoothed, r.truth);
      const std::string tag = std::string(encoders ? "encoders" : "pose") + (lossy ? "_lossy" : "");
      RecordProperty(tag + "_position_raw", scientific(raw.position));
      RecordProperty(tag + "_position_filtered", scientific(filtered.position));
      RecordProperty(tag + "_position_smoothed", scientific(smooth.position));
      RecordProperty(tag + "_heading_raw", scientific(raw.heading));
      RecordProperty(tag + "_heading_filtered", scientific(filtered.heading));
      RecordProperty(tag + "_heading_smoothed", scientific(smooth.heading));
      EXPECT_LT(smooth.position, 0.35 * raw.position);
      EXPECT_LT(smooth.heading, 0.35 * raw.heading);
      EXPECT_LT(smooth.position, 0.85 * filtered.position);
      EXPECT_LT(smooth.heading, 0.7 * filtered.heading);
    }
  }
}

// A noise-free log comes back as the true poses: the exact model explains it, so the smoother
// has nothing to correct (the filter assumes a 1e-6 floor on the measurement noise).
TEST(Smoother, ANoiseFreeLogIsReturnedAsItIs) {
  plant::SensorSettings exact;
  exact.encoders.enabled = true;
  const Recorded r = record(exact, 60, 4);
  NominalPredictor model = nominal_predictor();
  EstimatorSettings settings = EstimatorSettings::from_sensor(exact, kTs, plant::Parameters{});
  const std::vector<Pose> smoothed = smooth_poses(model, settings, r.log());
  ASSERT_EQ(smoothed.size(), r.truth.size());
  for (std::size_t k = 0; k < smoothed.size(); ++k) {
    EXPECT_MATRIX_NEAR(smoothed[k], r.truth[k], 1e-9) << "sample " << k;
  }
}

// The log's sizes must fit (n + 1 poses for n torques, and as many wheel speeds as poses or
// none) and its first pose must be known: otherwise std::invalid_argument.
TEST(Smoother, MismatchedSizesThrow) {
  const Recorded r = record(noisy_sensor(true), 10, 1);
  ASSERT_EQ(r.measured.size(), 11u);
  ASSERT_EQ(r.wheel_speeds.size(), 11u);
  NominalPredictor model = nominal_predictor();
  const EstimatorSettings settings =
      EstimatorSettings::from_sensor(noisy_sensor(true), kTs, plant::Parameters{});
  const std::span<const Pose> poses(r.measured);
  const std::span<const Torques> torques(r.torque);
  const std::span<const Eigen::Vector2d> wheels(r.wheel_speeds);
  EXPECT_NO_THROW((void)smooth_poses(model, settings, {poses, torques, wheels}));
  EXPECT_NO_THROW((void)smooth_poses(model, settings, {poses, torques, {}}));
  EXPECT_THROW((void)smooth_poses(model, settings, {poses.first(10), torques, wheels}),
               std::invalid_argument);
  EXPECT_THROW((void)smooth_poses(model, settings, {poses, torques.first(9), wheels}),
               std::invalid_argument);
  EXPECT_THROW((void)smooth_poses(model, settings, {poses, torques, wheels.first(10)}),
               std::invalid_argument);
  std::vector<Pose> lost_first = r.measured;
  lost_first[0].setConstant(kNaN);
  EXPECT_THROW((void)smooth_poses(model, settings, {lost_first, torques, wheels}),
               std::invalid_argument);
}

// ---- ident::condition_for_learning -----------------------------------------------------------

ident::IdentificationData identification_data(const plant::SensorSettings& sensor, int samples) {
  ident::DataSettings s;
  s.samples = samples;
  s.seed = 4;
  s.sensor = sensor;
  return ident::generate_data(s);
}

EstimatorSettings estimator_for(const plant::SensorSettings& sensor) {
  return EstimatorSettings::from_sensor(sensor, kTs, plant::Parameters{});
}

// An ideal sensor's data come back as they are; a late but exact one's are moved back by the
// delay (pose k is then the pose of sample k, exactly) and lose the last `delay` torques.
TEST(ConditionForLearning, AnIdealSensorChangesNothingAndADelayIsUndone) {
  plant::SensorSettings ideal;
  ideal.encoders.enabled = true;
  const ident::IdentificationData data = identification_data(ideal, 80);
  const ident::IdentificationData same =
      ident::condition_for_learning(data, ideal, estimator_for(ideal));
  ASSERT_EQ(same.samples(), data.samples());
  for (std::size_t k = 0; k < data.measured.size(); ++k) {
    EXPECT_MATRIX_NEAR(same.measured[k], data.measured[k], 0.0);
  }
  for (const int delay : {1, 3}) {
    SCOPED_TRACE(::testing::Message() << "delay " << delay);
    plant::SensorSettings late = ideal;
    late.delay_samples = delay;
    const ident::IdentificationData raw = identification_data(late, 80);
    const ident::IdentificationData d =
        ident::condition_for_learning(raw, late, estimator_for(late));
    ASSERT_EQ(d.samples(), raw.samples() - delay);
    ASSERT_EQ(d.measured.size(), d.torque.size() + 1);
    ASSERT_EQ(d.state.size(), d.measured.size());
    ASSERT_EQ(d.wheel_speeds.size(), d.measured.size());
    for (std::size_t k = 0; k < d.measured.size(); ++k) {
      EXPECT_MATRIX_NEAR(d.measured[k], d.state[k].pose(), 1e-12) << "sample " << k;
      EXPECT_MATRIX_NEAR(d.measured[k], raw.measured[k + static_cast<std::size_t>(delay)], 0.0);
      EXPECT_MATRIX_NEAR(d.wheel_speeds[k], raw.wheel_speeds[k], 0.0);
    }
    for (std::size_t k = 0; k < d.torque.size(); ++k) {
      EXPECT_MATRIX_NEAR(d.torque[k], raw.torque[k], 0.0);
    }
  }
}

// Noisy, late and lossy data are moved back and smoothed: the poses the identifier learns from
// are all finite and much closer to the true ones than what the sensor measured (measured: 0.18
// to 0.21 of the position error, 0.23 of the heading error).
TEST(ConditionForLearning, NoisyLateLossyDataAreSmoothed) {
  for (const bool encoders : {false, true}) {
    SCOPED_TRACE(::testing::Message() << "encoders " << encoders);
    plant::SensorSettings sensor = noisy_sensor(encoders);
    sensor.delay_samples = 2;
    sensor.dropout_probability = 0.1;
    const ident::IdentificationData raw = identification_data(sensor, 200);
    const ident::IdentificationData d =
        ident::condition_for_learning(raw, sensor, estimator_for(sensor));
    ASSERT_EQ(d.samples(), raw.samples() - 2);
    std::vector<Pose> truth, measured_on_time;
    for (std::size_t k = 0; k < d.measured.size(); ++k) {
      ASSERT_TRUE(d.measured[k].allFinite()) << "sample " << k;
      truth.push_back(d.state[k].pose());
      measured_on_time.push_back(raw.measured[k + 2]);
    }
    const Rms raw_error = rms_error(measured_on_time, truth);
    const Rms conditioned = rms_error(d.measured, truth);
    const std::string tag = encoders ? "encoders" : "pose";
    RecordProperty(tag + "_position_raw", scientific(raw_error.position));
    RecordProperty(tag + "_position_conditioned", scientific(conditioned.position));
    RecordProperty(tag + "_heading_raw", scientific(raw_error.heading));
    RecordProperty(tag + "_heading_conditioned", scientific(conditioned.heading));
    EXPECT_LT(conditioned.position, 0.35 * raw_error.position);
    EXPECT_LT(conditioned.heading, 0.35 * raw_error.heading);
  }
}

}  // namespace
