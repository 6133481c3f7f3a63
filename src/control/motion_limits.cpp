#include "anpc/control/motion_limits.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "anpc/control/baselines/torque_stage.hpp"
#include "anpc/plant/kinematics.hpp"

namespace anpc::control {

namespace {
using MotionRow = MotionLimits;
constexpr double kNoLimit = std::numeric_limits<double>::infinity();
const std::array kMotionLimitOptions{
    options::number<MotionRow>(
        "max_speed_mps", "--max-speed",
        "speed limit |v| of every controller [m/s] (inf: none; default 0.5)", 0.0, kNoLimit,
        [](MotionRow& s) -> double& { return s.max_speed_mps; }, true),
    options::number<MotionRow>(
        "max_reverse_speed_mps", "--max-reverse-speed",
        "reverse speed limit -v of every controller [m/s] (inf: none; default 0, forward "
        "only)",
        0.0, kNoLimit, [](MotionRow& s) -> double& { return s.max_reverse_speed_mps; }),
    options::number<MotionRow>(
        "max_angular_speed_radps", "--max-angular-speed",
        "angular speed limit |omega| of every controller [rad/s] (inf: none; default 2 pi, "
        "a turn a second)",
        0.0, kNoLimit, [](MotionRow& s) -> double& { return s.max_angular_speed_radps; }, true),
};
}  // namespace

std::span<const Option<MotionLimits>> motion_limit_options() { return kMotionLimitOptions; }

void MotionLimits::validate() const {
  check_options(motion_limit_options(), *this, "motion limits");
}

Torques limit_motion(const MotionLimits& limits, const plant::Parameters& nominal, double ts_s,
                     const Eigen::Vector2d& velocity, const Torques& tau,
                     const plant::TorqueLimits& torque_limits) {
  if (!limits.active() || !velocity.allFinite() || !tau.allFinite()) {
    return torque_limits.clamp(tau);
  }
  const Eigen::Vector2d high(limits.max_speed_mps, limits.max_angular_speed_radps);
  const Eigen::Vector2d low(-limits.max_reverse_speed_mps, -limits.max_angular_speed_radps);
  Eigen::Vector2d a = plant::accelerations_for_torques(nominal, tau);
  bool changed = false;
  for (int j = 0; j < 2; ++j) {
    const double end = velocity[j] + ts_s * a[j];
    // Beyond the limit already (a disturbance, a push), back to it.
    const double clamped = std::clamp(end, low[j], high[j]);
    if (clamped != end) {
      a[j] = (clamped - velocity[j]) / ts_s;
      changed = true;
    }
  }
  if (!changed) return torque_limits.clamp(tau);
  // Scaled as a whole into the wheel limits, not clipped per wheel: that keeps both accelerations
  // between zero and what they were, so each end velocity stays between the present one and its
  // limit (a clip of one wheel can turn the sum or the difference of the torques around).
  return baselines::scale_into_limits(plant::torques_for_accelerations(nominal, a), torque_limits);
}

}  // namespace anpc::control
