#pragma once
// The small kinematics the parts above the plant share: the arc of constant curvature between
// two poses and the map between wheel torques and accelerations on the model of eqs. 8-9.
//
// An arc of angle dtheta is (dtheta / 2) / sin(dtheta / 2) times its chord; its length over a
// sample, divided by the sample time, is the mean speed of a robot that moved along it. Near
// zero the ratio, its inverse and its derivative come from their series, below one cut-off for
// all three, kArcSeriesBelow = 2.5e-4 rad (of the half angle a). Measured against a long-double
// reference, 2000 angles in each of 48 log-spaced intervals from 1e-7 to 0.1 rad, the largest
// relative errors are:
// - sin(a) / a: the exact formula 1.2e-16 to 1.6e-16 at every angle; the series 1 - a^2 / 6
//   reaches that at a = 3.1e-4.
// - a / sin(a): exact 1.7e-16 to 2.2e-16; the series 1 + a^2 / 6 reaches it at 2.6e-4.
// - d/da sin(a) / a: exact 3 eps / a^2 (it cancels: 6.7e-4 at 1e-6, 1e-8 at 2.6e-4); the
//   series -a / 3 (error a^2 / 10) reaches it at 2.8e-4.
// Below 2.5e-4, under the first of these crossings, each series is as accurate as its exact
// formula or better; above it, the exact formula is.
// tests/plant/kinematics_test.cpp checks both branches against the exact values.

#include <Eigen/Core>

#include "anpc/core/types.hpp"
#include "anpc/plant/robot.hpp"

namespace anpc::plant {

/// Half angles [rad] below which the chord/arc ratios come from their series (see above).
inline constexpr double kArcSeriesBelow = 2.5e-4;

/// Chord per arc length of an arc of angle 2a: sin(a) / a.
[[nodiscard]] double chord_per_arc(double a) noexcept;
/// d/da of sin(a) / a: (a cos(a) - sin(a)) / a^2.
[[nodiscard]] double chord_per_arc_derivative(double a) noexcept;
/// Arc length per chord of an arc of angle 2a: a / sin(a).
[[nodiscard]] double arc_per_chord(double a) noexcept;

/// Mean velocity (v [m/s], omega [rad/s]) over a sample of ts_s seconds that goes from `from` to
/// `to` along the arc of constant curvature: the distance along the mean heading stretched from
/// chord to arc, and the turn. The turn is wrapped into (-pi, pi] (no sample turns by more than
/// half a revolution), so headings that jump by 2 pi between samples give the short way round,
/// and continuous headings are unchanged.
[[nodiscard]] Eigen::Vector2d arc_velocity(const Pose& from, const Pose& to, double ts_s) noexcept;

/// The increment from `pose` to `next` in arc coordinates, which the identifier's increment form
/// (ident/model.hpp) and the feedforward's inputs (control/neural_feedforward.hpp) use: the chord
/// p(next) - p(pose) in the robot frame at mid-sample, R(theta + dtheta / 2)^T (p(next) - p(pose))
/// = (u, w), returned as (u / chord_per_arc(dtheta / 2) [m], w [m], dtheta [rad], wrapped into
/// (-pi, pi]). On an arc of constant curvature the first entry is the arc length and w is zero.
[[nodiscard]] Eigen::Vector3d arc_increment(const Pose& pose, const Pose& next) noexcept;

/// Wheel torques (tau_R, tau_L) [N m] that give the accelerations (a_v [m/s^2], a_omega
/// [rad/s^2]) on the model of eqs. 8-9: tau_R + tau_L = a_v M r, tau_L - tau_R = a_omega 2 r I / L.
[[nodiscard]] Torques torques_for_accelerations(const Parameters& p,
                                                const Eigen::Vector2d& accelerations) noexcept;

/// Accelerations (a_v, a_omega) the model of eqs. 8-9 gives for the wheel torques (tau_R, tau_L).
[[nodiscard]] Eigen::Vector2d accelerations_for_torques(const Parameters& p,
                                                        const Torques& tau) noexcept;

}  // namespace anpc::plant
