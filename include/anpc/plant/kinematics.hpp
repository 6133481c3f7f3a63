#pragma once
// The small kinematics the parts above the plant share: the arc of constant curvature between
// two poses and the map between wheel torques and accelerations on the model of eqs. 8-9.
//
// An arc of angle dtheta is (dtheta / 2) / sin(dtheta / 2) times its chord; its length over a
// sample, divided by the sample time, is the mean speed of a robot that moved along it. Below
// kArcSeriesBelow = 0.5 rad of the half angle a (a turn of 1 rad in a sample) the ratio sin(a) / a
// and its derivative come from their Taylor series to a^14 (resp. a^15), the first term left out
// under 5e-20 of the sum, and a / sin(a) is its inverse: no sin or cos for any of the three,
// and the derivative, whose exact formula cancels (3 eps / a^2: 7e-4 at 1e-6 rad), as accurate as
// the ratio. Measured against a long-double reference on 642 angles from 1e-8 to 1 rad
// (tests/plant/kinematics_test.cpp, which checks both branches), the largest relative errors
// under the cut-off are 6.8e-17 for sin(a) / a, 1.7e-16 for a / sin(a) and 2.2e-16 for the
// derivative; above it the derivative's exact formula reaches 1.3e-15.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>

#include "anpc/core/types.hpp"
#include "anpc/plant/robot.hpp"

namespace anpc::plant {

/// Half angles [rad] below which the chord/arc ratios come from their series (see above).
inline constexpr double kArcSeriesBelow = 0.5;

namespace detail {
// The coefficients of sin(a) / a = sum_k c_k a^(2k), c_k = (-1)^k / (2k+1)!, k = 0..7, and of its
// derivative, sum_k d_k a^(2k-1) with d_k = 2k c_k, k = 1..8: each a quotient of exact integers
// (17! < 2^53), so rounded once.
constexpr std::array<double, 9> chord_series_coefficients(bool derivative) {
  std::array<double, 9> c{};
  double factorial = 1.0;
  for (int k = 0; k <= 8; ++k) {
    if (k > 0) factorial *= (2.0 * k) * (2.0 * k + 1.0);
    const double sign = k % 2 == 1 ? -1.0 : 1.0;
    c[static_cast<std::size_t>(k)] = (derivative ? sign * 2.0 * k : sign) / factorial;
  }
  return c;
}
inline constexpr std::array<double, 9> kChord = chord_series_coefficients(false);
inline constexpr std::array<double, 9> kChordDerivative = chord_series_coefficients(true);
}  // namespace detail

/// The series of sin(a) / a by Horner's rule in a^2, from the smallest term, for any scalar (the
/// benchmarks' automatic differentiation, bench/peers/, uses it too). Below kArcSeriesBelow the
/// first term left out is under 5e-20 of the sum (a^16 / 17!).
template <typename T>
[[nodiscard]] T chord_per_arc_series(const T& a) {
  const T x = a * a;
  T sum = T(detail::kChord[7]);
  for (std::size_t k = 7; k-- > 0;) sum = sum * x + detail::kChord[k];
  return sum;
}
/// The series of d/da sin(a) / a likewise (the first term left out: 18 a^17 / 19!).
template <typename T>
[[nodiscard]] T chord_per_arc_derivative_series(const T& a) {
  const T x = a * a;
  T sum = T(detail::kChordDerivative[8]);
  for (std::size_t k = 8; k-- > 1;) sum = sum * x + detail::kChordDerivative[k];
  return a * sum;
}

/// Chord per arc length of an arc of angle 2a, sin(a) / a, for any scalar: its series below
/// kArcSeriesBelow, the formula above. chord_per_arc is this for double; bench/peers/
/// differentiates it with Ceres's Jets.
template <typename T>
[[nodiscard]] T chord_per_arc_of(const T& a) {
  using std::abs;
  using std::sin;
  if (abs(a) < kArcSeriesBelow) return chord_per_arc_series(a);
  return sin(a) / a;
}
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
