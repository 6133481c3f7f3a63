#pragma once
// Fixed-interval smoothing of a logged run (Rauch-Tung-Striebel): the extended Kalman filter of
// state_estimator.hpp forward over the whole log, then a backward pass that gives every sample
// the estimate that all the measurements, before and after it, support. For learning from a
// real sensor offline: the identifier is trained on the smoothed poses instead of the noisy ones
// (docs/robustness.md measures the difference).

#include <span>
#include <vector>

#include "anpc/control/predictor.hpp"
#include "anpc/estimation/state_estimator.hpp"

namespace anpc::estimation {

/// A log on one time line: pose[k] the (noisy) pose measured of sample k (non-finite when lost),
/// torque[k] the torques held over [t(k), t(k+1)], wheel_speeds[k] the encoders' mean wheel
/// speeds over [t(k-1), t(k)] (empty: no encoders).
struct Log {
  std::span<const Pose> pose;                     ///< n + 1
  std::span<const Torques> torque;                ///< n
  std::span<const Eigen::Vector2d> wheel_speeds;  ///< n + 1, or empty
};

/// The smoothed poses (n + 1) of a log that starts at rest, through `model`'s step and Jacobians
/// with the noise settings of `settings` (its kind and delay are not used: the log must already
/// be on one time line). Throws std::invalid_argument when the sizes do not fit or the first
/// pose is not finite.
[[nodiscard]] std::vector<Pose> smooth_poses(control::Predictor& model,
                                             const EstimatorSettings& settings, const Log& log);

}  // namespace anpc::estimation
