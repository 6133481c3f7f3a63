#include "anpc/plant/kinematics.hpp"

#include <cmath>

namespace anpc::plant {

double chord_per_arc(double a) noexcept { return chord_per_arc_of(a); }

double chord_per_arc_derivative(double a) noexcept {
  if (std::abs(a) < kArcSeriesBelow) return chord_per_arc_derivative_series(a);
  return (a * std::cos(a) - std::sin(a)) / (a * a);
}

double arc_per_chord(double a) noexcept {
  if (std::abs(a) < kArcSeriesBelow) return 1.0 / chord_per_arc_series(a);
  return a / std::sin(a);
}

Eigen::Vector2d arc_velocity(const Pose& from, const Pose& to, double ts_s) noexcept {
  const double dtheta = wrap_angle(to.z() - from.z());
  const double mid = from.z() + 0.5 * dtheta;
  const double along = std::cos(mid) * (to.x() - from.x()) + std::sin(mid) * (to.y() - from.y());
  return {along * arc_per_chord(0.5 * dtheta) / ts_s, dtheta / ts_s};
}

Torques torques_for_accelerations(const Parameters& p,
                                  const Eigen::Vector2d& accelerations) noexcept {
  const double sum = accelerations.x() / p.linear_gain();    // tau_R + tau_L
  const double diff = accelerations.y() / p.angular_gain();  // tau_L - tau_R
  return {0.5 * (sum - diff), 0.5 * (sum + diff)};
}

Eigen::Vector2d accelerations_for_torques(const Parameters& p, const Torques& tau) noexcept {
  return {p.linear_gain() * (tau.x() + tau.y()), p.angular_gain() * (tau.y() - tau.x())};
}

Eigen::Vector3d arc_increment(const Pose& pose, const Pose& next) noexcept {
  const double dtheta = wrap_angle(next.z() - pose.z());
  const double dx = next.x() - pose.x(), dy = next.y() - pose.y();
  const double phi = pose.z() + 0.5 * dtheta;
  const double c = std::cos(phi), s = std::sin(phi);
  return {(c * dx + s * dy) / chord_per_arc(0.5 * dtheta), -s * dx + c * dy, dtheta};
}

}  // namespace anpc::plant
