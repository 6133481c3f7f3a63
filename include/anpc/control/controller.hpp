#pragma once
// The interface every tracking controller of anpc has: the adaptive neural predictive
// controller and the classical baselines alike, so that the closed loop and the comparison
// treat them the same way.

#include <span>
#include <string_view>

#include "anpc/core/types.hpp"
#include "anpc/plant/sensor.hpp"

namespace anpc::control {

/// What a controller receives at sample k (time t_k): what the robot measures, never its state.
/// Each controller turns it into its own state estimate (estimation::StateEstimator).
struct ControlInput {
  double t_s = 0.0;             ///< time of this sample
  Pose measured_pose{0, 0, 0};  ///< the pose measurement (noisy, late; non-finite when lost)
  bool has_wheel_speeds = false;
  /// Encoders: (right, left) mean wheel angular speed over the sample that ended [rad/s].
  Eigen::Vector2d wheel_speeds_radps{0, 0};
  /// reference[i] = q_r(t_k + i Ts), i = 0 .. size-1; size >= horizon() + 1.
  std::span<const Pose> reference;
  Torques last_applied{0, 0};  ///< the torques the plant applied over the previous sample

  [[nodiscard]] plant::Measurement measurement() const {
    return {measured_pose, has_wheel_speeds, wheel_speeds_radps};
  }
};

/// What a controller returns; the caller owns it.
struct ControlOutput {
  Torques tau{0, 0};           ///< torques to apply over [t_k, t_k + Ts] [N m] (tau_R, tau_L)
  Torques tau_ref{0, 0};       ///< steady-state / feedforward part [N m]
  Torques tau_feedback{0, 0};  ///< feedback correction tau' [N m]
  /// The controller's estimate of the present pose (its state estimator's), for the record.
  Pose estimated_pose{0, 0, 0};
  int iterations = 0;  ///< optimiser iterations spent this step (0 if none)
  /// The speed limits (control::MotionLimits) changed the torques this step.
  bool motion_limited = false;
  double cost = 0.0;  ///< the controller's objective after the step, if it has one
  Status status = Status::Ok;
};

class Controller {
 public:
  virtual ~Controller() = default;
  /// Prepares for a run that starts at `initial_pose` at rest.
  virtual void reset(const Pose& initial_pose) = 0;
  /// One control step. Allocation-free and exception-free; never returns a non-finite torque.
  virtual Status step(const ControlInput& input, ControlOutput& output) noexcept = 0;
  /// Number of future reference samples needed beyond the present one.
  [[nodiscard]] virtual int horizon() const = 0;
  [[nodiscard]] virtual std::string_view name() const = 0;
};

}  // namespace anpc::control
