#pragma once
// The interface every tracking controller of anpc has: the adaptive neural predictive
// controller and the classical baselines alike, so that the closed loop and the comparison
// treat them the same way.

#include <span>
#include <string_view>

#include "anpc/core/types.hpp"

namespace anpc::control {

/// What a controller receives at sample k (time t_k).
struct ControlInput {
  double t_s = 0.0;             ///< time of this sample
  Pose measured_pose{0, 0, 0};  ///< the pose measurement (possibly noisy and delayed)
  /// Wheel-encoder velocities (v [m/s], omega [rad/s]) for controllers that use them. The neural
  /// controller, like the paper's, uses only the pose.
  Eigen::Vector2d measured_velocity{0, 0};
  /// reference[i] = q_r(t_k + i Ts), i = 0 .. size-1; size >= horizon() + 1.
  std::span<const Pose> reference;
  Torques last_applied{0, 0};  ///< the torques the plant applied over the previous sample
};

/// What a controller returns; the caller owns it.
struct ControlOutput {
  Torques tau{0, 0};           ///< torques to apply over [t_k, t_k + Ts] [N m] (tau_R, tau_L)
  Torques tau_ref{0, 0};       ///< steady-state / feedforward part [N m]
  Torques tau_feedback{0, 0};  ///< feedback correction tau' [N m]
  int iterations = 0;          ///< optimiser iterations spent this step (0 if none)
  double cost = 0.0;           ///< the controller's objective after the step, if it has one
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
