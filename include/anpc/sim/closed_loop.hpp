#pragma once
// The closed loop: plant, pose sensor, controller and reference trajectory, sample by sample,
// and the tracking metrics of a run.

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "anpc/control/controller.hpp"
#include "anpc/plant/plants.hpp"
#include "anpc/plant/robot.hpp"
#include "anpc/plant/sensor.hpp"
#include "anpc/trajectory/trajectory.hpp"

namespace anpc::sim {

struct ClosedLoopSettings {
  double sample_time_s = 0.5;  ///< Ts
  double duration_s = 50.0;    ///< the run covers t = 0 .. duration (duration / Ts + 1 samples)
  Pose initial_pose{0, 0, 0};  ///< the robot starts here at rest
  double transient_s = 10.0;   ///< metrics "after the transient" count samples with t >= this
  /// The run stops as lost when the position error passes this [m] (infinity: never).
  double lost_position_error_m = 1.0;
  /// A sample slipped when a wheel's contact point moved faster than this over the ground [m/s].
  double slip_threshold_mps = 0.01;
  plant::Robot::Settings robot;
  plant::EngineSettings engine;  ///< the catalogue robot of `robot`, or a robot file in MuJoCo
  plant::SensorSettings sensor;
  void validate() const;  ///< throws std::invalid_argument
};

/// One sample of a run: the state at t and the torques applied over [t, t + Ts].
struct SampleRecord {
  double t_s = 0.0;
  Pose reference{0, 0, 0};
  /// The reference's (v_r, omega_r) at t: the mean of its arc velocities over [t - Ts, t] and
  /// [t, t + Ts] (plant/kinematics.hpp, arc_velocity).
  Eigen::Vector2d reference_velocity{0, 0};
  PlantState state;         ///< true state at t (before measurement noise)
  Pose measured{0, 0, 0};   ///< what the controller saw
  Pose estimated{0, 0, 0};  ///< the controller's estimate of the pose at t
  bool has_wheel_speeds = false;
  Eigen::Vector2d wheel_speeds_radps{0, 0};  ///< what the encoders gave (right, left)
  Torques tau{0, 0};                         ///< applied (after saturation)
  Torques tau_ref{0, 0};
  Torques tau_feedback{0, 0};
  Pose error{0, 0, 0};  ///< q_r - q in the world frame, theta wrapped
  int iterations = 0;
  Status status = Status::Ok;
  bool motion_limited = false;  ///< the speed limits changed the controller's torques
  double compute_us = 0.0;      ///< wall time of the controller's step
  /// Largest position error against the reference on the plant's internal steps within
  /// [t, t + Ts] (0 on the last sample).
  double max_position_error_between_m = 0.0;
  /// The largest wheel slip speed within [t, t + Ts] (plant::Plant::last_peak_slip_mps).
  double slip_speed_mps = 0.0;
};

/// Why a run stopped before its end.
enum class LossReason {
  PositionError,      ///< the position error passed ClosedLoopSettings::lost_position_error_m
  NonFiniteEstimate,  ///< the controller's state estimate stopped being finite
  NonFiniteState,     ///< the plant's state stopped being finite
  Flipped,            ///< the robot tipped over (plant::PlantFault::Flipped)
  LeftFloor,          ///< the robot left the floor (plant::PlantFault::LeftFloor)
};
[[nodiscard]] std::string_view to_string(LossReason reason);

/// A run that lost the robot: the sample where it did, and why. Its samples end there.
struct TrackingLoss {
  double t_s = 0.0;
  LossReason reason = LossReason::PositionError;
  double position_error_m = 0.0;  ///< |(e_x, e_y)| at that sample
  double bound_m = 0.0;           ///< the bound it passed (for PositionError)
  /// What the samples of the kLossWindow_s before the loss show, the causes a run can see: how
  /// many there were, and of them those with a wheel's torque at the plant's limit, those whose
  /// torques the speed limits changed, those whose step stopped on the iteration limit and those
  /// in which a wheel slipped.
  int window_samples = 0;
  int torque_limited = 0;
  int speed_limited = 0;
  int iteration_limited = 0;
  int slipping = 0;
};
/// The time before a loss whose samples TrackingLoss counts the causes over [s].
inline constexpr double kLossWindow_s = 5.0;
/// The share of those samples from which describe() names a cause.
inline constexpr double kLossCauseShare = 0.2;
/// One line that says what happened, e.g. "the position error 1.23 m passed the bound of 1 m
/// at t = 12.5 s", and the causes the samples before it show with the setting to change ("; in
/// the 5 s before it, the torques were at their limits on 85 % of the samples (torque_limits)").
[[nodiscard]] std::string describe(const TrackingLoss& loss);

struct Metrics {
  Pose mse{0, 0, 0};  ///< over all samples (the paper's figure)
  Pose max_abs_error_after_transient{0, 0, 0};
  Pose rms_after_transient{0, 0, 0};
  Torques max_abs_torque{0, 0};
  double control_effort = 0.0;          ///< sum over samples of tau_R^2 + tau_L^2 [N^2 m^2]
  double torque_total_variation = 0.0;  ///< sum of |tau(k+1) - tau(k)| over both wheels
  double max_position_error_at_samples_after_transient_m = 0.0;
  double max_position_error_between_samples_m = 0.0;  ///< after the transient
  /// Direction changes of v, crossing from beyond +1 mm/s to beyond -1 mm/s or back (so that a
  /// stop is not one), over the whole run and over the samples after the transient.
  int velocity_reversals_whole_run = 0;
  int velocity_reversals_after_transient = 0;
  double peak_speed_mps = 0.0;            ///< max |v| at the samples, whole run
  double peak_angular_speed_radps = 0.0;  ///< max |omega| at the samples, whole run
  double reference_peak_speed_mps = 0.0;  ///< the reference's fastest sample (chord / Ts)
  int motion_limited_samples = 0;         ///< samples whose torques the speed limits changed
  /// Samples in which a wheel slipped (its slip speed passed the plant's threshold,
  /// ClosedLoopSettings::slip_threshold_mps), and the largest slip speed, whole run.
  int wheel_slip_samples = 0;
  double peak_slip_speed_mps = 0.0;
  std::array<int, 5> status_counts{};  ///< indexed by Status
  double compute_us_median = 0.0, compute_us_p99 = 0.0, compute_us_max = 0.0;
  int samples = 0;
  /// Set when the run stopped early, having lost the robot (run_closed_loop).
  std::optional<TrackingLoss> lost;
  /// The fraction of the steps that stopped on the iteration limit.
  [[nodiscard]] double max_iterations_fraction() const {
    return samples > 0 ? status_counts[static_cast<std::size_t>(Status::MaxIterations)] /
                             static_cast<double>(samples)
                       : 0.0;
  }
};

struct RunResult {
  std::vector<SampleRecord> samples;
  Metrics metrics;
};

/// Runs the closed loop. The controller is reset to the initial pose first. The run stops at the
/// first sample whose position error passes the bound or whose state estimate or plant state is
/// not finite (Metrics::lost); that sample is the last recorded.
[[nodiscard]] RunResult run_closed_loop(const ClosedLoopSettings& settings,
                                        const trajectory::Trajectory& reference,
                                        control::Controller& controller);
/// The same on `plant` (any plant::Plant; settings.robot and settings.engine are not used), reset
/// to the initial pose at rest first. A plant fault (plant::Plant::fault) loses the robot.
[[nodiscard]] RunResult run_closed_loop(const ClosedLoopSettings& settings,
                                        const trajectory::Trajectory& reference,
                                        control::Controller& controller, plant::Plant& plant);

/// The metrics of a run's samples; a sample slipped when its slip speed passes
/// `slip_threshold_mps`.
[[nodiscard]] Metrics compute_metrics(const std::vector<SampleRecord>& samples, double transient_s,
                                      double slip_threshold_mps = 0.01);

/// The metrics of a run recorded elsewhere (a robot's log, a loop of one's own) with the closed
/// loop's loss test: each sample's error from its reference and true pose; the run is lost at the
/// first sample whose position error passes settings.lost_position_error_m, and the samples
/// after it are dropped, with the causes the samples before it show (TrackingLoss, `limits`
/// being the torque limits the run had); the metrics as compute_metrics with settings'
/// transient and slip threshold.
[[nodiscard]] Metrics metrics_of_record(std::vector<SampleRecord>& samples,
                                        const ClosedLoopSettings& settings,
                                        const plant::TorqueLimits& limits);

}  // namespace anpc::sim
