#include "anpc/control/baselines/torque_stage.hpp"

#include <algorithm>
#include <cmath>

#include "anpc/plant/kinematics.hpp"

namespace anpc::control::baselines {

ReferenceMotion reference_motion(std::span<const Pose> window, int i, double ts_s) {
  const auto at = [&](int j) { return window[static_cast<std::size_t>(j)]; };
  const Eigen::Vector2d here = plant::arc_velocity(at(i), at(i + 1), ts_s);
  const Eigen::Vector2d next = plant::arc_velocity(at(i + 1), at(i + 2), ts_s);
  const Eigen::Vector2d before =
      i == 0 ? Eigen::Vector2d(2.0 * here - next) : plant::arc_velocity(at(i - 1), at(i), ts_s);
  ReferenceMotion m;
  m.velocity = 0.5 * (before + here);
  m.acceleration = (0.5 * (here + next) - m.velocity) / ts_s;
  return m;
}

Torques scale_into_limits(const Torques& tau, const plant::TorqueLimits& limits) {
  const double ratio = std::max(std::abs(tau.x()) / limits.max_abs_right_Nm,
                                std::abs(tau.y()) / limits.max_abs_left_Nm);
  if (!(ratio > 1.0)) return tau;
  return limits.clamp(tau / ratio);  // the clamp only removes rounding beyond the limit
}

Eigen::Vector2d clamp_velocity(const Eigen::Vector2d& command, const MotionLimits& limits) {
  return {std::clamp(command.x(), -limits.max_reverse_speed_mps, limits.max_speed_mps),
          std::clamp(command.y(), -limits.max_angular_speed_radps, limits.max_angular_speed_radps)};
}

TorqueStageResult velocity_torque_stage(const plant::Parameters& nominal,
                                        const plant::TorqueLimits& limits, double ts_s,
                                        double velocity_loop_gain,
                                        const Eigen::Vector2d& commanded_velocity,
                                        const Eigen::Vector2d& measured_velocity,
                                        const Eigen::Vector2d& reference_acceleration) {
  const Eigen::Vector2d accelerations =
      reference_acceleration + velocity_loop_gain / ts_s * (commanded_velocity - measured_velocity);
  TorqueStageResult r;
  r.tau_ref = plant::torques_for_accelerations(nominal, reference_acceleration);
  r.tau = scale_into_limits(plant::torques_for_accelerations(nominal, accelerations), limits);
  return r;
}

bool input_is_finite(const Pose& measured_pose, const Eigen::Vector2d& measured_velocity,
                     std::span<const Pose> reference, std::size_t count) {
  if (!measured_pose.allFinite() || !measured_velocity.allFinite()) return false;
  if (reference.size() < count) return false;
  return std::all_of(reference.begin(), reference.begin() + static_cast<std::ptrdiff_t>(count),
                     [](const Pose& p) { return p.allFinite(); });
}

}  // namespace anpc::control::baselines
