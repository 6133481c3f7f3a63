#pragma once
// Basic types shared by every part of anpc: poses, torques, plant states and step statuses.

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <string_view>

namespace anpc {

/// Pose of the axle centre in the world frame: (x [m], y [m], theta [rad]).
using Pose = Eigen::Vector3d;
/// Wheel torques, always in the paper's order (tau_R, tau_L) [N m] (eq. 66: G = [tau_R, tau_L,
/// ...]).
using Torques = Eigen::Vector2d;

/// Full plant state s = (x, y, theta, v, omega) of eqs. 4, 8, 9 (docs/paper-notes.md sec. 1).
struct PlantState {
  double x_m = 0.0;
  double y_m = 0.0;
  double theta_rad = 0.0;
  double v_mps = 0.0;        ///< linear velocity [m/s]
  double omega_radps = 0.0;  ///< angular velocity [rad/s]
  /// Wheel rotation since the run began [rad], what an encoder counts (not part of the dynamics:
  /// phi_R_dot = (v - omega L / 2) / r, phi_L_dot = (v + omega L / 2) / r).
  double wheel_angle_right_rad = 0.0;
  double wheel_angle_left_rad = 0.0;

  [[nodiscard]] Pose pose() const { return {x_m, y_m, theta_rad}; }
};

/// Status of a real-time step. Never an exception, never a magic number.
enum class Status {
  Ok,             ///< converged or finished the configured work
  MaxIterations,  ///< stopped on the iteration limit; the output is the best iterate
  TimeBudget,     ///< stopped on the time budget; the output is the best iterate
  NonFinite,      ///< a non-finite number appeared; the output is a safe fallback
  InvalidInput,   ///< the input was unusable (e.g. non-finite measurement); safe fallback
};

[[nodiscard]] constexpr std::string_view to_string(Status s) {
  switch (s) {
    case Status::Ok:
      return "ok";
    case Status::MaxIterations:
      return "max_iterations";
    case Status::TimeBudget:
      return "time_budget";
    case Status::NonFinite:
      return "non_finite";
    case Status::InvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

/// Wraps an angle into (-pi, pi].
[[nodiscard]] inline double wrap_angle(double a) {
  // Inside the interval already (nearly every call: errors and increments of one sample)
  // std::remainder would return a itself, exactly; it costs 2% of a control step.
  if (a > -std::numbers::pi && a <= std::numbers::pi) return a;
  constexpr double two_pi = 2.0 * std::numbers::pi;
  a = std::remainder(a, two_pi);  // in [-pi, pi]
  return a <= -std::numbers::pi ? a + two_pi : a;
}

/// Pose error q_r - q in the world frame with the orientation error wrapped (docs/paper-notes.md
/// sec. 2).
[[nodiscard]] inline Pose pose_error(const Pose& reference, const Pose& actual) {
  Pose e = reference - actual;
  e.z() = wrap_angle(e.z());
  return e;
}

/// Pose error expressed in the robot frame of `actual` (eq. 27), orientation error wrapped.
[[nodiscard]] inline Pose pose_error_robot_frame(const Pose& reference, const Pose& actual) {
  const double c = std::cos(actual.z());
  const double s = std::sin(actual.z());
  const double dx = reference.x() - actual.x();
  const double dy = reference.y() - actual.y();
  return {c * dx + s * dy, -s * dx + c * dy, wrap_angle(reference.z() - actual.z())};
}

[[nodiscard]] inline bool all_finite(const auto& m) { return m.allFinite(); }

}  // namespace anpc
