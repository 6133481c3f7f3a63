#pragma once
// The state estimator between the sensor and a controller: it turns what the robot measures
// (plant::Measurement: a noisy, late, sometimes lost pose and, optionally, wheel speeds) into the
// present state z(k) of a control::Predictor, the one the controller predicts through (the neural
// identifier's state, or the nominal physics' (x, y, theta, v, omega)).
//
//   None: the predictor's own observe (series-parallel: the measured pose, the rest of the state
//         from the model and the last poses), what the paper's controller does.
//   Ekf:  an extended Kalman filter on the predictor's step and its Jacobians,
//           predict  z <- F(z, tau),  P <- A P A^T + B Q_tau B^T + Q_pose
//           update   the pose (H = [I_3 0]) and, with encoders, the mean velocity over the sample
//                    (Predictor::mean_velocity) with the wheel speeds turned into (v, omega),
//         Q_tau the covariance of an unknown torque per wheel equal to the process accelerations
//         on the nominal robot. A known pose delay of d samples is compensated: the filter runs d
//         samples behind, where the pose belongs, and its estimate is predicted forward with the
//         torques applied since (and the encoder readings of those samples, which are not late).
//
// The estimate feeds the controller. With online adaptation the predictor learns from the
// filtered poses of the samples the measurements belong to (it is handed them through observe,
// d samples late), not from the forward prediction, which is its own. Allocation-free and
// exception-free after construction.

#include <Eigen/Core>
#include <optional>
#include <string_view>
#include <vector>

#include "anpc/control/predictor.hpp"
#include "anpc/plant/robot.hpp"
#include "anpc/plant/sensor.hpp"

namespace anpc::estimation {

enum class EstimatorKind { None, Ekf };
[[nodiscard]] std::string_view to_string(EstimatorKind kind);
[[nodiscard]] std::optional<EstimatorKind> estimator_kind_from_string(std::string_view s);

struct EstimatorSettings {
  EstimatorKind kind = EstimatorKind::None;
  double sample_time_s = 0.5;
  int delay_samples = 0;  ///< the pose's known delay [samples], compensated by the EKF
  // Measurement noise (R); from_sensor() copies the sensor's.
  double pose_std_position_m = 0.0;    ///< on x and y [m]
  double pose_std_heading_rad = 0.0;   ///< on theta [rad]
  bool use_encoders = true;            ///< fuse wheel speeds when the measurement has them
  double wheel_speed_std_radps = 0.0;  ///< per wheel [rad/s]
  int counts_per_revolution = 0;       ///< the encoders' quantisation (0: none)
  // Process noise (Q) per sample, as unknown accelerations of the robot (docs/robustness.md).
  double process_linear_acceleration_std_mps2 = 0.001;      ///< on v_dot [m/s^2]
  double process_angular_acceleration_std_radps2 = 0.0025;  ///< on omega_dot [rad/s^2]
  double process_position_std_m = 2e-5;                     ///< model error on x, y per sample [m]
  double process_heading_std_rad = 2e-5;  ///< model error on theta per sample [rad]
  // Initial uncertainty of the pose (the robot starts at rest, so the rest of z is known).
  double initial_position_std_m = 0.01;
  double initial_heading_std_rad = 0.02;
  /// The catalogue robot: its wheel radius and axle turn wheel speeds into (v, omega), its mass
  /// and inertia turn the process accelerations into torques.
  plant::Parameters nominal;

  /// The EKF when the pose is not ideal (noisy, late or lossy), else None; the measurement noise
  /// and delay are the sensor's.
  [[nodiscard]] static EstimatorSettings from_sensor(const plant::SensorSettings& sensor,
                                                     double sample_time_s,
                                                     const plant::Parameters& nominal);
  void validate() const;  ///< throws std::invalid_argument naming the setting
};

class StateEstimator {
 public:
  /// `predictor` must outlive the estimator. Allocates its workspace once; throws
  /// std::invalid_argument on bad settings.
  StateEstimator(EstimatorSettings settings, control::Predictor& predictor);

  /// Starts over for a run that begins at `initial` at rest.
  void reset(const Pose& initial);
  /// One sample k: its measurement and the torques applied over [t(k-1), t(k)] (zero at k = 0).
  /// Ok; InvalidInput when the pose was lost (the estimate was predicted without it) or the
  /// torques were not finite (None: the estimate was kept; Ekf: they were taken as zero);
  /// NonFinite when the filter produced a
  /// non-finite number (the estimate restarts from the measured pose).
  Status update(const plant::Measurement& measurement, const Torques& last_applied) noexcept;

  /// The present state z(k) [predictor.state_size()].
  [[nodiscard]] const Eigen::VectorXd& state() const { return state_; }
  [[nodiscard]] Pose pose() const { return state_.head<3>(); }
  /// The covariance of the filter's own (delayed) state [n x n]; zero for None.
  [[nodiscard]] const Eigen::MatrixXd& covariance() const { return covariance_; }
  /// The filter's covariance after its last prediction, before the measurement (for smoothing).
  [[nodiscard]] const Eigen::MatrixXd& last_predicted_covariance() const {
    return predicted_covariance_;
  }
  /// True when wheel speeds are fused (the predictor's state carries the mean velocity).
  [[nodiscard]] bool fuses_encoders() const { return fuse_encoders_; }
  [[nodiscard]] const EstimatorSettings& settings() const { return settings_; }
  [[nodiscard]] const control::Predictor& predictor() const { return predictor_; }

 private:
  void predict(Eigen::VectorXd& z, Eigen::MatrixXd& p, const Torques& tau) noexcept;
  void update_pose(Eigen::VectorXd& z, Eigen::MatrixXd& p, const Pose& measured) noexcept;
  void update_encoders(Eigen::VectorXd& z, Eigen::MatrixXd& p, const Torques& last_tau,
                       const Eigen::Vector2d& wheel_speeds_radps) noexcept;
  [[nodiscard]] std::size_t slot(long sample) const;

  EstimatorSettings settings_;
  control::Predictor& predictor_;
  int n_;
  int torque_first_ = 0, torque_count_ = 0;  // Predictor::torque_entries
  bool fuse_encoders_ = false;
  Eigen::Matrix3d pose_noise_ = Eigen::Matrix3d::Zero();          // R of the pose
  Eigen::Matrix2d velocity_noise_ = Eigen::Matrix2d::Zero();      // R of (v, omega) from wheels
  Eigen::Matrix2d torque_noise_ = Eigen::Matrix2d::Zero();        // Q_tau (tau_R, tau_L)
  Eigen::Matrix3d pose_process_noise_ = Eigen::Matrix3d::Zero();  // Q_pose

  long samples_ = 0;                            // samples seen since reset
  Eigen::VectorXd state_;                       // z(k), the output
  Eigen::VectorXd delayed_;                     // the filter's state at max(k - d, 0)
  Eigen::MatrixXd covariance_;                  // its covariance
  Eigen::MatrixXd predicted_covariance_;        // before its last measurement update
  std::vector<Torques> torque_history_;         // tau(j) at slot(j), d + 1 of them
  std::vector<Eigen::Vector2d> wheel_history_;  // wheel speeds of sample j at slot(j)
  std::vector<char> wheel_valid_;               // whether sample j had them

  // Workspace.
  Eigen::VectorXd next_;
  Eigen::MatrixXd a_, b_, work_, forward_covariance_;
  Eigen::MatrixXd gain3_;       // n x 3
  Eigen::MatrixXd gain2_;       // n x 2
  Eigen::MatrixXd cross_;       // n x 2, P H^T of the encoders
  Eigen::MatrixXd h_velocity_;  // 2 x n
};

}  // namespace anpc::estimation
