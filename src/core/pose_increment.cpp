#include "anpc/core/pose_increment.hpp"

#include <cmath>

namespace anpc {

Eigen::Vector3d arc_increment(const Pose& pose, const Pose& next) {
  const double dtheta = wrap_angle(next.z() - pose.z());
  const double dx = next.x() - pose.x(), dy = next.y() - pose.y();
  const double phi = pose.z() + 0.5 * dtheta;
  const double c = std::cos(phi), s = std::sin(phi);
  // u / sinc(dtheta / 2), with the series of sinc near zero.
  const double half = 0.5 * dtheta;
  const double sinc = std::abs(half) < 1e-4 ? 1.0 - half * half / 6.0 : std::sin(half) / half;
  return {(c * dx + s * dy) / sinc, -s * dx + c * dy, dtheta};
}

}  // namespace anpc
