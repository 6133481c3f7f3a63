#pragma once
// What the predictive controller's files share (src/control/predictive_*.cpp): internal to the
// library.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "anpc/control/controller.hpp"
#include "anpc/core/types.hpp"

namespace anpc::control::predictive_detail {

inline void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("predictive controller: " + what);
}
inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// Speed (v, omega) over one sample from its two poses (see the header) and its derivatives with
/// respect to the later pose (columns 0-2) and the earlier one (3-5).
struct SampleSpeed {
  Eigen::Vector2d value;
  Eigen::Matrix<double, 2, 6> d_pose;
};
inline SampleSpeed sample_speed(const Pose& from, const Pose& to, double ts) {
  const double dx = to.x() - from.x();
  const double dy = to.y() - from.y();
  const double mid = 0.5 * (from.z() + to.z());
  const double c = std::cos(mid) / ts;
  const double s = std::sin(mid) / ts;
  const double d_mid = 0.5 * (-dx * s + dy * c);  // dv / dtheta of either pose
  SampleSpeed out;
  out.value = {dx * c + dy * s, (to.z() - from.z()) / ts};
  out.d_pose << c, s, d_mid, -c, -s, d_mid,  //
      0, 0, 1.0 / ts, 0, 0, -1.0 / ts;
  return out;
}

/// The window reaches t + (N + tail + 1) Delta (`horizon` samples past the present) and every
/// pose in it is finite.
inline bool window_usable(const ControlInput& input, int horizon) {
  return input.reference.size() >= static_cast<std::size_t>(horizon) + 1 &&
         std::all_of(input.reference.begin(), input.reference.end(),
                     [](const Pose& p) { return p.allFinite(); });
}

}  // namespace anpc::control::predictive_detail
