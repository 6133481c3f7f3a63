#include "anpc/plant/sensor.hpp"

#include <cmath>
#include <stdexcept>

namespace anpc::plant {

void SensorSettings::validate() const {
  if (!std::isfinite(noise_std_position_m) || noise_std_position_m < 0.0) {
    throw std::invalid_argument("noise_std_position_m must be finite and >= 0");
  }
  if (!std::isfinite(noise_std_heading_rad) || noise_std_heading_rad < 0.0) {
    throw std::invalid_argument("noise_std_heading_rad must be finite and >= 0");
  }
  if (delay_samples < 0 || delay_samples > 1000) {
    throw std::invalid_argument("delay_samples must be in [0, 1000]");
  }
}

PoseSensor::PoseSensor(SensorSettings settings) : settings_(settings) {
  settings_.validate();
  history_.resize(static_cast<std::size_t>(settings_.delay_samples) + 1);
  reset(Pose::Zero());
}

void PoseSensor::reset(const Pose& initial) {
  rng_.seed(settings_.seed);
  normal_.reset();
  for (auto& p : history_) p = initial;
  head_ = 0;
}

Pose PoseSensor::measure(const Pose& true_pose) {
  history_[head_] = true_pose;
  head_ = (head_ + 1) % history_.size();
  Pose out = history_[head_];  // the oldest entry: delay_samples ago
  if (settings_.noise_std_position_m > 0.0) {
    out.x() += settings_.noise_std_position_m * normal_(rng_);
    out.y() += settings_.noise_std_position_m * normal_(rng_);
  }
  if (settings_.noise_std_heading_rad > 0.0) {
    out.z() += settings_.noise_std_heading_rad * normal_(rng_);
  }
  return out;
}

}  // namespace anpc::plant
