#pragma once
// Kanayama, Kimura, Miyazaki, Noguchi (1990), "A stable tracking control method for an
// autonomous mobile robot", followed by a computed-torque stage on the nominal model.
//
// With the pose error in the robot frame e = (e_x, e_y, e_theta) (eq. 27 of the paper) and the
// reference velocities (v_r, omega_r) estimated from the reference window:
//   v_c     = v_r cos(e_theta) + k_x e_x
//   omega_c = omega_r + v_r (k_y e_y + k_theta sin(e_theta))
// then the torque stage of torque_stage.hpp turns (v_c, omega_c) into wheel torques.

#include <memory>
#include <span>
#include <string_view>

#include "anpc/control/baselines/estimated_state.hpp"
#include "anpc/control/baselines/torque_stage.hpp"
#include "anpc/control/context.hpp"
#include "anpc/control/controller.hpp"
#include "anpc/control/motion_limits.hpp"
#include "anpc/core/option.hpp"
#include "anpc/plant/robot.hpp"

namespace anpc::control {

struct KanayamaSettings {
  double k_x_per_s = 0.5;         ///< k_x [1/s]
  double k_y_per_m2 = 36.0;       ///< k_y [1/m^2]
  double k_theta_per_m = 8.0;     ///< k_theta [1/m]
  double velocity_loop_gain = 1;  ///< fraction of the deadbeat velocity loop, in (0, 1]
  /// Throws std::invalid_argument naming the offending setting: its row of kanayama_options().
  void validate() const;
};

/// The settings' table: each gain's key (a scenario's `controller.kanayama` mapping), range and
/// place; validate() checks against it.
[[nodiscard]] std::span<const Option<KanayamaSettings>> kanayama_options();

class Kanayama final : public Controller {
 public:
  using Settings = KanayamaSettings;
  /// The context's nominal model is what the torque stage inverts; the velocity command is
  /// clamped to its speed limits and the torques pass through limit_motion(). Throws
  /// std::invalid_argument on a bad context or settings.
  explicit Kanayama(const ControlContext& context = {}, Settings settings = {});

  void reset(const Pose& initial_pose) override;
  /// Estimates the pose and velocity from the measurement, then applies control(). Allocation-
  /// free and exception-free. Without a usable estimate or reference the output is zero torque
  /// with Status::InvalidInput.
  Status step(const ControlInput& input, ControlOutput& output) noexcept override;
  /// The law on a given pose and velocity (v [m/s], omega [rad/s]) and the input's reference.
  Status control(const Pose& pose, const Eigen::Vector2d& velocity, const ControlInput& input,
                 ControlOutput& output) const noexcept;
  /// Two future samples: the reference velocity at now and the acceleration over the sample.
  [[nodiscard]] int horizon() const override { return 2; }
  [[nodiscard]] std::string_view name() const override { return "kanayama"; }
  [[nodiscard]] const ControlContext& context() const { return context_; }
  [[nodiscard]] const Settings& settings() const { return settings_; }
  [[nodiscard]] const baselines::EstimatedState& estimated_state() const { return *state_; }

  /// The velocity law alone: (v_c, omega_c) from the robot-frame error and (v_r, omega_r).
  [[nodiscard]] Eigen::Vector2d velocity_command(const Pose& error_robot_frame,
                                                 const Eigen::Vector2d& reference_velocity) const;

 private:
  ControlContext context_;
  Settings settings_;
  std::unique_ptr<baselines::EstimatedState> state_;
};

}  // namespace anpc::control
