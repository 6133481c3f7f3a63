#pragma once
// The plant interface: all that the closed loop, the identification data, the sensor and the
// metrics know of a robot. The catalogue robot of eqs. 4, 8, 9 (plant/robot.hpp) is one
// implementation, the MuJoCo robot (plant/mujoco_plant.hpp) another, and a user's own robot or
// simulator can be a third (docs/plants.md says what an implementation must do).
//
// A plant holds its torques constant over a sample (zero-order hold) and integrates inside it as
// finely as it needs. Controllers never see it: they get the sensor's measurements of its state.

#include <span>
#include <string_view>

#include "anpc/core/types.hpp"
#include "anpc/plant/limits.hpp"

namespace anpc::plant {

/// A physical failure of the plant, which ends a run as lost.
enum class PlantFault {
  None,
  NonFinite,  ///< the state stopped being finite (or the physics engine gave up on it)
  Flipped,    ///< the chassis tilted past 60 degrees
  LeftFloor,  ///< the chassis rose more than a wheel radius above its height at rest
};
/// "none", "non_finite", "flipped", "left_floor".
[[nodiscard]] std::string_view to_string(PlantFault fault);

class Plant {
 public:
  virtual ~Plant() = default;

  /// Starts over at `state` at time `t_s`: the pose, and the velocities (zero: at rest), the
  /// wheels rolling without slip at that velocity, their angles as given.
  virtual void reset(const PlantState& state, double t_s = 0.0) = 0;

  /// Applies `tau_command` (R, L) [N m], saturated to torque_limits(), over [t, t + ts_s] and
  /// returns the saturated command, the torques actually applied. substep_poses[i] receives the
  /// pose at t + (i + 1) ts_s / substep_poses.size() (the last one is the pose at the end of the
  /// sample). Allocation-free.
  virtual Torques step(const Torques& tau_command, double ts_s,
                       std::span<Pose> substep_poses = {}) = 0;

  /// The true state now: the pose of the axle centre, its body velocity (v, omega) and the
  /// wheel angles. For metrics and the sensor only.
  [[nodiscard]] virtual const PlantState& state() const = 0;
  /// The wheels' angular speeds now (R, L) [rad/s], plant truth.
  [[nodiscard]] virtual Eigen::Vector2d wheel_speeds_radps() const = 0;
  [[nodiscard]] virtual double time_s() const = 0;
  /// The largest torque each wheel takes; step() saturates to it and every controller keeps
  /// within it.
  [[nodiscard]] virtual TorqueLimits torque_limits() const = 0;

  /// The largest wheel slip speed within the last sample: the speed of a wheel's contact point
  /// over the ground, 0 for a wheel that rolls [m/s].
  [[nodiscard]] virtual double last_peak_slip_mps() const { return 0.0; }
  /// How many poses within a sample step() can give (at equal fractions of it): the run checks
  /// the position error between samples on them.
  [[nodiscard]] virtual int substeps_per_sample() const = 0;
  /// Whether reset() takes a state in motion (velocities other than zero) at any time. The
  /// identifier's Jacobian check resets the plant at each sample of its data; it is not measured
  /// on a plant that starts only at rest.
  [[nodiscard]] virtual bool resets_in_motion() const { return true; }
  /// A physical failure seen in the last sample, or None.
  [[nodiscard]] virtual PlantFault fault() const { return PlantFault::None; }
};

}  // namespace anpc::plant
