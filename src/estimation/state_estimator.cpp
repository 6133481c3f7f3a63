#include "anpc/estimation/state_estimator.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <tuple>

namespace anpc::estimation {

std::string_view to_string(EstimatorKind kind) {
  switch (kind) {
    case EstimatorKind::None:
      return "none";
    case EstimatorKind::Ekf:
      return "ekf";
  }
  return "unknown";
}

std::optional<EstimatorKind> estimator_kind_from_string(std::string_view s) {
  if (s == "none") return EstimatorKind::None;
  if (s == "ekf") return EstimatorKind::Ekf;
  return std::nullopt;
}

namespace {
void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("state estimator: " + what);
}
bool non_negative(double v) { return std::isfinite(v) && v >= 0.0; }
// The smallest measurement standard deviations the filter assumes, so that an ideal sensor's
// exact pose still gives an invertible innovation covariance.
constexpr double kMinPositionStd_m = 1e-6;
constexpr double kMinHeadingStd_rad = 1e-6;
constexpr double kMinWheelSpeedStd_radps = 1e-6;

// Wheel speeds (w_R, w_L) -> (v, omega) = (r (w_R + w_L) / 2, r (w_L - w_R) / L).
Eigen::Matrix2d wheel_speeds_to_velocity(const plant::Parameters& p) {
  Eigen::Matrix2d m;
  m << p.wheel_radius_m / 2, p.wheel_radius_m / 2, -p.wheel_radius_m / p.axle_length_m,
      p.wheel_radius_m / p.axle_length_m;
  return m;
}
}  // namespace

EstimatorSettings EstimatorSettings::from_sensor(const plant::SensorSettings& sensor,
                                                 double sample_time_s,
                                                 const plant::Parameters& nominal) {
  EstimatorSettings s;
  s.kind = sensor.ideal_pose() ? EstimatorKind::None : EstimatorKind::Ekf;
  s.sample_time_s = sample_time_s;
  s.delay_samples = sensor.delay_samples;
  s.pose_std_position_m = sensor.noise_std_position_m;
  s.pose_std_heading_rad = sensor.noise_std_heading_rad;
  s.wheel_speed_std_radps = sensor.encoders.noise_std_radps;
  s.counts_per_revolution = sensor.encoders.counts_per_revolution;
  s.nominal = nominal;
  return s;
}

void EstimatorSettings::validate() const {
  require(std::isfinite(sample_time_s) && sample_time_s > 0.0, "sample_time_s must be > 0");
  require(delay_samples >= 0 && delay_samples <= 1000, "delay_samples must be in [0, 1000]");
  require(non_negative(pose_std_position_m), "pose_std_position_m must be finite and >= 0");
  require(non_negative(pose_std_heading_rad), "pose_std_heading_rad must be finite and >= 0");
  require(non_negative(wheel_speed_std_radps), "wheel_speed_std_radps must be finite and >= 0");
  require(counts_per_revolution >= 0, "counts_per_revolution must be >= 0");
  require(non_negative(process_linear_acceleration_std_mps2),
          "process_linear_acceleration_std_mps2 must be finite and >= 0");
  require(non_negative(process_angular_acceleration_std_radps2),
          "process_angular_acceleration_std_radps2 must be finite and >= 0");
  require(non_negative(process_position_std_m), "process_position_std_m must be finite and >= 0");
  require(non_negative(process_heading_std_rad), "process_heading_std_rad must be finite and >= 0");
  require(non_negative(initial_position_std_m), "initial_position_std_m must be finite and >= 0");
  require(non_negative(initial_heading_std_rad), "initial_heading_std_rad must be finite and >= 0");
  nominal.validate();
}

StateEstimator::StateEstimator(EstimatorSettings settings, control::Predictor& predictor)
    : settings_(settings), predictor_(predictor), n_(predictor.state_size()) {
  settings_.validate();
  require(n_ >= 3, "the predictor's state must start with the pose");
  const auto d = static_cast<std::size_t>(settings_.delay_samples);
  state_.setZero(n_);
  delayed_.setZero(n_);
  covariance_.setZero(n_, n_);
  predicted_covariance_.setZero(n_, n_);
  torque_history_.assign(d + 1, Torques::Zero());
  wheel_history_.assign(d + 1, Eigen::Vector2d::Zero());
  wheel_valid_.assign(d + 1, 0);
  next_.setZero(n_);
  a_.setZero(n_, n_);
  b_.setZero(n_, 2);
  work_.setZero(n_, n_);
  forward_covariance_.setZero(n_, n_);
  gain3_.setZero(n_, 3);
  gain2_.setZero(n_, 2);
  cross_.setZero(n_, 2);
  h_velocity_.setZero(2, n_);

  const EstimatorSettings& s = settings_;
  const double sp = std::max(s.pose_std_position_m, kMinPositionStd_m);
  const double sh = std::max(s.pose_std_heading_rad, kMinHeadingStd_rad);
  pose_noise_.diagonal() << sp * sp, sp * sp, sh * sh;
  pose_process_noise_.diagonal() << s.process_position_std_m * s.process_position_std_m,
      s.process_position_std_m * s.process_position_std_m,
      s.process_heading_std_rad * s.process_heading_std_rad;

  // Wheel speeds (w_R, w_L) -> (v, omega) = (r (w_R + w_L) / 2, r (w_L - w_R) / L); each wheel's
  // error is its noise plus the quantisation of two counts (variance q^2 / 6, q = 2 pi / (cpr Ts)).
  const plant::Parameters& p = s.nominal;
  double wheel_var = std::pow(std::max(s.wheel_speed_std_radps, kMinWheelSpeedStd_radps), 2);
  if (s.counts_per_revolution > 0) {
    const double q = 2.0 * std::numbers::pi / (s.counts_per_revolution * s.sample_time_s);
    wheel_var += q * q / 6.0;
  }
  const Eigen::Matrix2d to_velocity = wheel_speeds_to_velocity(p);
  velocity_noise_ = wheel_var * to_velocity * to_velocity.transpose();

  // The process accelerations (a_v, a_omega) as wheel torques on the catalogue robot:
  // tau_R + tau_L = a_v M r, tau_L - tau_R = a_omega 2 r I / L.
  Eigen::Matrix2d to_torque;
  const double sum = p.mass_kg * p.wheel_radius_m;
  const double difference = 2.0 * p.wheel_radius_m * p.inertia_kgm2 / p.axle_length_m;
  to_torque << sum / 2, -difference / 2, sum / 2, difference / 2;
  const Eigen::Vector2d accel_var(
      s.process_linear_acceleration_std_mps2 * s.process_linear_acceleration_std_mps2,
      s.process_angular_acceleration_std_radps2 * s.process_angular_acceleration_std_radps2);
  torque_noise_ = to_torque * accel_var.asDiagonal() * to_torque.transpose();

  std::tie(torque_first_, torque_count_) = predictor_.torque_entries();
  require(torque_first_ >= 0 && torque_count_ >= 0 && torque_first_ + torque_count_ <= n_,
          "the predictor's torque entries lie outside its state");
  // Whether the predictor's state carries what the encoders measure (asked once, at z = 0).
  Eigen::Vector2d unused;
  fuse_encoders_ =
      s.use_encoders && predictor_.mean_velocity(state_, Torques::Zero(), unused, &h_velocity_);
  reset(Pose::Zero());
}

void StateEstimator::reset(const Pose& initial) {
  predictor_.reset(initial);
  predictor_.current_state(state_);
  delayed_ = state_;
  covariance_.setZero();
  if (settings_.kind != EstimatorKind::None) {
    const double sp = settings_.initial_position_std_m, sh = settings_.initial_heading_std_rad;
    covariance_.diagonal().head<3>() << sp * sp, sp * sp, sh * sh;
  }
  predicted_covariance_ = covariance_;
  std::fill(torque_history_.begin(), torque_history_.end(), Torques::Zero());
  std::fill(wheel_valid_.begin(), wheel_valid_.end(), 0);
  samples_ = 0;
}

std::size_t StateEstimator::slot(long sample) const {
  return static_cast<std::size_t>(sample % static_cast<long>(torque_history_.size()));
}

void StateEstimator::predict(Eigen::VectorXd& z, Eigen::MatrixXd& p, const Torques& tau) noexcept {
  predictor_.step(z, tau, next_, &a_, &b_);
  z = next_;
  // The torques the state records are the ones applied, exactly: the unknown torques of the
  // process noise act on the robot, not on that record (with them there, the pose measurement
  // "corrected" the record, and the identifier's response to it made a late pose oscillate:
  // docs/robustness.md).
  b_.middleRows(torque_first_, torque_count_).setZero();
  work_.noalias() = a_ * p;
  p.noalias() = work_ * a_.transpose();
  gain2_.noalias() = b_ * torque_noise_;
  p.noalias() += gain2_ * b_.transpose();
  p.topLeftCorner<3, 3>() += pose_process_noise_;
}

void StateEstimator::update_pose(Eigen::VectorXd& z, Eigen::MatrixXd& p,
                                 const Pose& measured) noexcept {
  Eigen::Vector3d innovation = measured - z.head<3>();
  innovation.z() = wrap_angle(innovation.z());
  const Eigen::Matrix3d s = p.topLeftCorner<3, 3>() + pose_noise_;
  const Eigen::LLT<Eigen::Matrix3d> llt(s);
  if (llt.info() != Eigen::Success) return;
  const Eigen::Matrix3d s_inverse = llt.solve(Eigen::Matrix3d::Identity());
  // K = P H^T S^-1 with H = [I 0]: P's first three columns.
  gain3_.noalias() = p.leftCols<3>() * s_inverse;
  z.noalias() += gain3_ * innovation;
  work_.noalias() = gain3_ * p.topRows<3>();
  p -= work_;
  work_ = p.transpose();
  p = 0.5 * (p + work_);
}

void StateEstimator::update_encoders(Eigen::VectorXd& z, Eigen::MatrixXd& p,
                                     const Torques& last_tau,
                                     const Eigen::Vector2d& wheel_speeds_radps) noexcept {
  Eigen::Vector2d predicted;
  if (!predictor_.mean_velocity(z, last_tau, predicted, &h_velocity_)) return;
  const Eigen::Vector2d measured = wheel_speeds_to_velocity(settings_.nominal) * wheel_speeds_radps;
  cross_.noalias() = p * h_velocity_.transpose();  // P H^T
  Eigen::Matrix2d s;
  s.noalias() = h_velocity_ * cross_;
  s += velocity_noise_;
  const Eigen::LLT<Eigen::Matrix2d> llt(s);
  if (llt.info() != Eigen::Success) return;
  const Eigen::Matrix2d s_inverse = llt.solve(Eigen::Matrix2d::Identity());
  gain2_.noalias() = cross_ * s_inverse;  // K = P H^T S^-1
  z.noalias() += gain2_ * (measured - predicted);
  work_.noalias() = gain2_ * cross_.transpose();  // K H P
  p -= work_;
  work_ = p.transpose();
  p = 0.5 * (p + work_);
}

Status StateEstimator::update(const plant::Measurement& measurement,
                              const Torques& last_applied) noexcept {
  const long k = samples_;
  const bool torques_ok = k == 0 || last_applied.allFinite();
  if (settings_.kind == EstimatorKind::None) {
    if (!torques_ok) return Status::InvalidInput;  // the predictor keeps its state
    ++samples_;
    predictor_.observe(measurement.pose, k > 0 ? last_applied : Torques::Zero());
    predictor_.current_state(state_);
    return measurement.pose.allFinite() ? Status::Ok : Status::InvalidInput;
  }
  const long d = settings_.delay_samples;
  // Unknown torques are taken as none, so that the filter stays on the sensor's time line.
  if (k > 0) torque_history_[slot(k - 1)] = torques_ok ? last_applied : Torques::Zero();
  const bool wheels =
      fuse_encoders_ && measurement.has_wheel_speeds && measurement.wheel_speeds_radps.allFinite();
  wheel_history_[slot(k)] = measurement.wheel_speeds_radps;
  wheel_valid_[slot(k)] = wheels ? 1 : 0;

  // The delayed filter: at sample j = k - d, where the pose measured now belongs (before the
  // delay has passed, the sensor repeats the initial pose: the filter stays at j = 0).
  const long j = std::max(k - d, 0L);
  if (k - d >= 1) {
    predict(delayed_, covariance_, torque_history_[slot(j - 1)]);
    predicted_covariance_ = covariance_;
    if (wheel_valid_[slot(j)] != 0) {
      update_encoders(delayed_, covariance_, torque_history_[slot(j - 1)], wheel_history_[slot(j)]);
    }
  }
  const bool pose_ok = measurement.pose.allFinite();
  if (pose_ok) update_pose(delayed_, covariance_, measurement.pose);
  // Forward to sample k with the torques applied since (and the encoders of those samples).
  state_ = delayed_;
  if (j < k) {
    forward_covariance_ = covariance_;
    for (long i = j; i < k; ++i) {
      predict(state_, forward_covariance_, torque_history_[slot(i)]);
      if (wheel_valid_[slot(i + 1)] != 0) {
        update_encoders(state_, forward_covariance_, torque_history_[slot(i)],
                        wheel_history_[slot(i + 1)]);
      }
    }
  }
  ++samples_;
  if (!state_.allFinite() || !covariance_.allFinite()) {
    const Pose restart = pose_ok ? Pose(measurement.pose) : Pose(delayed_.head<3>());
    reset(restart.allFinite() ? restart : Pose::Zero());
    return Status::NonFinite;
  }
  // The model learns (when it adapts) from the filtered pose of the sample the measurement
  // belongs to, on its own time line; the forward prediction is the model's own and teaches
  // it nothing.
  // A lost pose teaches nothing either: the model is handed none and coasts.
  if (k - d >= 1) {
    predictor_.observe(pose_ok ? Pose(delayed_.head<3>())
                               : Pose::Constant(std::numeric_limits<double>::quiet_NaN()),
                       torque_history_[slot(j - 1)]);
  }
  return pose_ok && torques_ok ? Status::Ok : Status::InvalidInput;
}

}  // namespace anpc::estimation
