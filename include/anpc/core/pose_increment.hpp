#pragma once
// The pose increment over a sample in arc coordinates, which the identifier's increment form
// (ident/model.hpp) and the feedforward controller's inputs (control/neural_feedforward.hpp)
// both use: the chord p(k+1) - p(k) expressed in the robot frame at mid-sample,
// R(theta_k + dtheta / 2)^T (p(k+1) - p(k)) = (u, w), written as (u / sinc(dtheta / 2), w,
// dtheta). On an arc of constant curvature the first entry is the arc length and w is zero.

#include <Eigen/Core>

#include "anpc/core/types.hpp"

namespace anpc {

/// The increment from `pose` to `next` in arc coordinates (arc length [m], lateral offset [m],
/// heading change [rad], the last wrapped to (-pi, pi]).
[[nodiscard]] Eigen::Vector3d arc_increment(const Pose& pose, const Pose& next);

}  // namespace anpc
