#pragma once
// What the robot measures: its pose (seeded Gaussian noise, a delay of whole samples, lost
// samples) and, optionally, its wheel encoders (the mean angular speed of each wheel over the
// sample that ended, from quantised counts, with noise). Controllers, estimators and
// identifiers see only this, never the plant's state.

#include <cstdint>
#include <random>
#include <vector>

#include "anpc/core/types.hpp"

namespace anpc::plant {

/// Wheel encoders, read on the robot at the control rate (no delay).
struct EncoderSettings {
  bool enabled = false;
  double noise_std_radps = 0.0;   ///< per wheel, on the angular speed [rad/s]
  int counts_per_revolution = 0;  ///< 0: not quantised; else the speed is (counts) 2 pi / (cpr Ts)
  void validate() const;          ///< throws std::invalid_argument
  friend bool operator==(const EncoderSettings&, const EncoderSettings&) = default;
};

struct SensorSettings {
  double noise_std_position_m = 0.0;   ///< standard deviation on x and y [m]
  double noise_std_heading_rad = 0.0;  ///< standard deviation on theta [rad]
  int delay_samples = 0;               ///< the pose measured at sample k is the pose of k - delay
  double dropout_probability = 0.0;    ///< chance that a sample's pose is lost (non-finite)
  EncoderSettings encoders = {};
  std::uint64_t seed = 1;
  /// True when the pose arrives exact, on time and always (encoders may still be present).
  [[nodiscard]] bool ideal_pose() const {
    return noise_std_position_m == 0.0 && noise_std_heading_rad == 0.0 && delay_samples == 0 &&
           dropout_probability == 0.0;
  }
  void validate() const;  ///< throws std::invalid_argument
};

/// One sample's measurement.
struct Measurement {
  Pose pose{0, 0, 0};  ///< non-finite when the sample was lost
  bool has_wheel_speeds = false;
  /// (right, left) mean wheel angular speed over the sample that ended [rad/s]; at k = 0, when
  /// no sample has ended, noise alone.
  Eigen::Vector2d wheel_speeds_radps{0, 0};
};

class PoseSensor {
 public:
  explicit PoseSensor(SensorSettings settings);
  /// Starts over: the pose history is filled with `initial` (what the sensor reports until the
  /// delay has passed), the encoders count from `initial_state`'s wheel angles, and the noise
  /// generator is re-seeded.
  void reset(const Pose& initial);
  void reset(const PlantState& initial_state);
  /// Feeds the true pose of this sample and returns the pose measurement. Allocation-free.
  Pose measure(const Pose& true_pose);
  /// The whole measurement of this sample from the true state; `sample_time_s` is the time since
  /// the last call (the encoders' counting window). Allocation-free.
  Measurement measure(const PlantState& true_state, double sample_time_s);
  [[nodiscard]] const SensorSettings& settings() const { return settings_; }

 private:
  [[nodiscard]] double counts(double wheel_angle_rad) const;

  SensorSettings settings_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  // Streams of their own, so that dropout and encoders leave the pose's noise draws as they were.
  std::mt19937_64 dropout_rng_, encoder_rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::normal_distribution<double> encoder_normal_{0.0, 1.0};
  std::vector<Pose> history_;  // ring buffer of delay + 1 true poses
  std::size_t head_ = 0;
  Eigen::Vector2d last_counts_{0, 0};  // (right, left) at the last sample
  bool have_counts_ = false;
};

}  // namespace anpc::plant
