#pragma once
// Pose measurement: seeded Gaussian noise and a delay of whole samples.

#include <cstdint>
#include <random>
#include <vector>

#include "anpc/core/types.hpp"

namespace anpc::plant {

struct SensorSettings {
  double noise_std_position_m = 0.0;  ///< standard deviation on x and y [m]
  double noise_std_heading_rad = 0.0; ///< standard deviation on theta [rad]
  int delay_samples = 0;              ///< the measurement at sample k is the pose of k - delay
  std::uint64_t seed = 1;
  void validate() const;  ///< throws std::invalid_argument
};

class PoseSensor {
 public:
  explicit PoseSensor(SensorSettings settings);
  /// Starts over: the history is filled with `initial` (what the sensor reports until the delay
  /// has passed) and the noise generator is re-seeded.
  void reset(const Pose& initial);
  /// Feeds the true pose of this sample and returns the measurement. Allocation-free.
  Pose measure(const Pose& true_pose);
  [[nodiscard]] const SensorSettings& settings() const { return settings_; }

 private:
  SensorSettings settings_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::vector<Pose> history_;  // ring buffer of delay + 1 true poses
  std::size_t head_ = 0;
};

}  // namespace anpc::plant
