#include "anpc/plant/sensor.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace anpc::plant {

void EncoderSettings::validate() const {
  if (!std::isfinite(noise_std_radps) || noise_std_radps < 0.0) {
    throw std::invalid_argument("encoders.noise_std_radps must be finite and >= 0");
  }
  if (counts_per_revolution < 0 || counts_per_revolution > 100000000) {
    throw std::invalid_argument("encoders.counts_per_revolution must be in [0, 1e8]");
  }
}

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
  if (!(dropout_probability >= 0.0 && dropout_probability < 1.0)) {
    throw std::invalid_argument("dropout_probability must be in [0, 1)");
  }
  encoders.validate();
}

PoseSensor::PoseSensor(SensorSettings settings) : settings_(settings) {
  settings_.validate();
  history_.resize(static_cast<std::size_t>(settings_.delay_samples) + 1);
  reset(Pose::Zero());
}

void PoseSensor::reset(const Pose& initial) {
  PlantState s;
  s.x_m = initial.x();
  s.y_m = initial.y();
  s.theta_rad = initial.z();
  reset(s);
}

void PoseSensor::reset(const PlantState& initial_state) {
  rng_.seed(settings_.seed);
  dropout_rng_.seed(settings_.seed ^ 0xD809D809D809D809ULL);
  encoder_rng_.seed(settings_.seed ^ 0xE7C0DE5E7C0DE5EULL);
  normal_.reset();
  uniform_.reset();
  encoder_normal_.reset();
  for (auto& p : history_) p = initial_state.pose();
  head_ = 0;
  last_counts_ = {counts(initial_state.wheel_angle_right_rad),
                  counts(initial_state.wheel_angle_left_rad)};
  have_counts_ = true;
}

double PoseSensor::counts(double wheel_angle_rad) const {
  const int cpr = settings_.encoders.counts_per_revolution;
  if (cpr == 0) return wheel_angle_rad;  // unquantised: the angle itself
  return std::floor(wheel_angle_rad * cpr / (2.0 * std::numbers::pi));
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
  if (settings_.dropout_probability > 0.0 &&
      uniform_(dropout_rng_) < settings_.dropout_probability) {
    out.setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  return out;
}

Measurement PoseSensor::measure(const PlantState& true_state, double sample_time_s) {
  Measurement m;
  m.pose = measure(true_state.pose());
  const EncoderSettings& e = settings_.encoders;
  if (!e.enabled) return m;
  const Eigen::Vector2d now{counts(true_state.wheel_angle_right_rad),
                            counts(true_state.wheel_angle_left_rad)};
  const double per_count =
      e.counts_per_revolution == 0 ? 1.0 : 2.0 * std::numbers::pi / e.counts_per_revolution;
  m.has_wheel_speeds = true;
  m.wheel_speeds_radps = sample_time_s > 0.0 && have_counts_
                             ? Eigen::Vector2d((now - last_counts_) * per_count / sample_time_s)
                             : Eigen::Vector2d::Zero();
  if (e.noise_std_radps > 0.0) {
    m.wheel_speeds_radps.x() += e.noise_std_radps * encoder_normal_(encoder_rng_);
    m.wheel_speeds_radps.y() += e.noise_std_radps * encoder_normal_(encoder_rng_);
  }
  last_counts_ = now;
  return m;
}

}  // namespace anpc::plant
