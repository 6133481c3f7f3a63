#pragma once
// The closed loop: plant, pose sensor, controller and reference trajectory, sample by sample,
// and the tracking metrics of a run.

#include <array>
#include <vector>

#include "anpc/control/controller.hpp"
#include "anpc/plant/robot.hpp"
#include "anpc/plant/sensor.hpp"
#include "anpc/trajectory/trajectory.hpp"

namespace anpc::sim {

struct ClosedLoopSettings {
  double sample_time_s = 0.5;  ///< Ts
  double duration_s = 50.0;    ///< the run covers t = 0 .. duration (duration / Ts + 1 samples)
  Pose initial_pose{0, 0, 0};  ///< the robot starts here at rest
  double transient_s = 10.0;   ///< metrics "after the transient" count samples with t >= this
  plant::Robot::Settings robot;
  plant::SensorSettings sensor;
  void validate() const;  ///< throws std::invalid_argument
};

/// One sample of a run: the state at t and the torques applied over [t, t + Ts].
struct SampleRecord {
  double t_s = 0.0;
  Pose reference{0, 0, 0};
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
  double compute_us = 0.0;  ///< wall time of the controller's step
  /// Largest position error against the reference on the plant's internal steps within
  /// [t, t + Ts] (0 on the last sample).
  double max_position_error_between_m = 0.0;
};

struct Metrics {
  Pose mse{0, 0, 0};  ///< over all samples (the paper's figure)
  Pose max_abs_error_after_transient{0, 0, 0};
  Pose rms_after_transient{0, 0, 0};
  Torques max_abs_torque{0, 0};
  double control_effort = 0.0;          ///< sum over samples of tau_R^2 + tau_L^2 [N^2 m^2]
  double torque_total_variation = 0.0;  ///< sum of |tau(k+1) - tau(k)| over both wheels
  double max_position_error_at_samples_after_transient_m = 0.0;
  double max_position_error_between_samples_m = 0.0;  ///< after the transient
  int velocity_reversals = 0;  ///< direction changes of v (beyond +/-1 mm/s) after the transient
  std::array<int, 5> status_counts{};  ///< indexed by Status
  double compute_us_median = 0.0, compute_us_p99 = 0.0, compute_us_max = 0.0;
  int samples = 0;
};

struct RunResult {
  std::vector<SampleRecord> samples;
  Metrics metrics;
};

/// Runs the closed loop. The controller is reset to the initial pose first.
[[nodiscard]] RunResult run_closed_loop(const ClosedLoopSettings& settings,
                                        const trajectory::Trajectory& reference,
                                        control::Controller& controller);

/// The metrics of a run's samples.
[[nodiscard]] Metrics compute_metrics(const std::vector<SampleRecord>& samples, double transient_s);

}  // namespace anpc::sim
