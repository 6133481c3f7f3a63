#pragma once
// What the classical baselines share: the reference motion estimated from the reference window,
// and the torque stage that turns desired accelerations into wheel torques on the nominal model.
//
// Sign convention (the paper's, eq. 9): tau_L - tau_R > 0 gives omega_dot > 0 (counter-clockwise).
// Torques are ordered (tau_R, tau_L) everywhere.

#include <span>

#include "anpc/control/motion_limits.hpp"
#include "anpc/core/types.hpp"
#include "anpc/plant/robot.hpp"

namespace anpc::control::baselines {

/// Reference velocity at one sample of the window and the reference acceleration over the sample
/// that follows it.
struct ReferenceMotion {
  Eigen::Vector2d velocity{0, 0};      ///< (v_r [m/s], omega_r [rad/s]) at the sample
  Eigen::Vector2d acceleration{0, 0};  ///< (a_r [m/s^2], alpha_r [rad/s^2]) over the sample
};

/// Reference motion at sample i of the window (needs window.size() >= i + 3) by finite
/// differences: the velocity at a sample is the mean of the two neighbouring arc velocities
/// (extrapolated to second order at i = 0, where no earlier sample exists), the acceleration the
/// difference of the velocities at i and i + 1 over ts.
[[nodiscard]] ReferenceMotion reference_motion(std::span<const Pose> window, int i, double ts_s);

/// Brings `tau` inside the wheel limits by scaling it as a whole towards zero, which keeps the
/// ratio of linear to angular acceleration (the curvature the robot accelerates along).
[[nodiscard]] Torques scale_into_limits(const Torques& tau, const plant::TorqueLimits& limits);

/// The torque stage of the velocity-command baselines (computed torque on the nominal model):
///   a = a_r + velocity_loop_gain (u_c - u_measured) / ts,
/// i.e. the reference acceleration plus, at gain 1, the acceleration that reaches the commanded
/// velocities u_c = (v_c, omega_c) at the end of the sample (deadbeat). `tau_ref` receives the
/// feedforward part a_r alone. The result is scaled into the limits.
struct TorqueStageResult {
  Torques tau{0, 0};
  Torques tau_ref{0, 0};
};
[[nodiscard]] TorqueStageResult velocity_torque_stage(
    const plant::Parameters& nominal, const plant::TorqueLimits& limits, double ts_s,
    double velocity_loop_gain, const Eigen::Vector2d& commanded_velocity,
    const Eigen::Vector2d& measured_velocity, const Eigen::Vector2d& reference_acceleration);

/// The velocity command (v, omega) clamped into the speed limits.
[[nodiscard]] Eigen::Vector2d clamp_velocity(const Eigen::Vector2d& command,
                                             const MotionLimits& limits);

/// True when the measurement and the first `count` reference poses are finite.
[[nodiscard]] bool input_is_finite(const Pose& measured_pose,
                                   const Eigen::Vector2d& measured_velocity,
                                   std::span<const Pose> reference, std::size_t count);

}  // namespace anpc::control::baselines
