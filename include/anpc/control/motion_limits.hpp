#pragma once
// Speed limits of the robot, honoured by every controller (docs/control.md, "A start a robot can
// take"): what the robot's drive can do, not what the reference asks for.
//
// Each controller plans within them in its own way (the predictive controller penalises the
// predicted speeds beyond them, the baselines clamp their velocity commands), and every one
// passes its torques through limit_motion() last, which makes them hard on the catalogue model:
// the velocity the torques would reach at the end of the sample,
//   v(t + Ts) = v(t) + Ts (tau_R + tau_L) / (M r),
//   omega(t + Ts) = omega(t) + Ts L (tau_L - tau_R) / (2 r I)
// (eqs. 8-9 without the disturbance), stays within the limits, or, when the robot is already
// beyond one, comes back to it (as far as the wheel torque limits let it).

#include <limits>
#include <numbers>
#include <span>

#include "anpc/core/option.hpp"
#include "anpc/core/types.hpp"
#include "anpc/plant/robot.hpp"

namespace anpc::control {

struct MotionLimits {
  /// |v| at most [m/s]. The default suits the paper's robot (0.65 kg, 33 mm wheels): twice the
  /// fastest reference of the paper's cases (the lemniscate's 0.27 m/s), about 145 rpm at the
  /// wheel.
  double max_speed_mps = 0.5;
  /// -v at most [m/s]: 0 drives forward only, as every reference of the paper does.
  double max_reverse_speed_mps = 0.0;
  /// |omega| at most [rad/s]: a turn a second, the wheels then at +/- omega L / 2 = 0.33 m/s
  /// on the spot. Above the pi rad/s of the square's corners at Ts = 0.5 s, which turn the
  /// reference by pi / 2 within a sample.
  double max_angular_speed_radps = 2.0 * std::numbers::pi;

  /// No limits at all (what the paper's controller had).
  [[nodiscard]] static MotionLimits none() {
    constexpr double inf = std::numeric_limits<double>::infinity();
    return {inf, inf, inf};
  }
  [[nodiscard]] bool active() const {
    constexpr double inf = std::numeric_limits<double>::infinity();
    return max_speed_mps < inf || max_reverse_speed_mps < inf || max_angular_speed_radps < inf;
  }
  /// Throws std::invalid_argument unless the speeds are positive and the reverse speed is >= 0
  /// (infinite is allowed): the rows of motion_limit_options().
  void validate() const;
};

/// The limits' table (keys of a scenario's `controller:` section, read into the context's
/// limits); validate() checks against it.
[[nodiscard]] std::span<const Option<MotionLimits>> motion_limit_options();

/// The torques closest to `tau` (in the robot's linear and angular acceleration, each clamped on
/// its own) whose end-of-sample velocity on the `nominal` model, from `velocity` = (v, omega) at
/// t, is within `limits`; then scaled as a whole into the wheel torque limits, which win (the
/// velocity then ends between the present one and the limit). Returns `tau` unchanged when it
/// already keeps to them. Allocation-free.
[[nodiscard]] Torques limit_motion(const MotionLimits& limits, const plant::Parameters& nominal,
                                   double ts_s, const Eigen::Vector2d& velocity, const Torques& tau,
                                   const plant::TorqueLimits& torque_limits);

}  // namespace anpc::control
