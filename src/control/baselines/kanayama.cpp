#include "anpc/control/baselines/kanayama.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace anpc::control {

namespace {
using KanayamaRow = KanayamaSettings;
const std::array kKanayamaOptions{
    options::number<KanayamaRow>(
        "k_x_per_s", {}, "gain k_x [1/s]", 0.0, kUnbounded,
        [](KanayamaRow& s) -> double& { return s.k_x_per_s; }, true),
    options::number<KanayamaRow>(
        "k_y_per_m2", {}, "gain k_y [1/m^2]", 0.0, kUnbounded,
        [](KanayamaRow& s) -> double& { return s.k_y_per_m2; }, true),
    options::number<KanayamaRow>(
        "k_theta_per_m", {}, "gain k_theta [1/m]", 0.0, kUnbounded,
        [](KanayamaRow& s) -> double& { return s.k_theta_per_m; }, true),
    options::number<KanayamaRow>("velocity_loop_gain", {},
                                 "fraction of the deadbeat velocity loop, in (0, 1]", 1e-6, 1.0,
                                 [](KanayamaRow& s) -> double& { return s.velocity_loop_gain; }),
};
}  // namespace

std::span<const Option<KanayamaSettings>> kanayama_options() { return kKanayamaOptions; }

void KanayamaSettings::validate() const {
  check_options(kanayama_options(), *this, "KanayamaSettings");
}

Kanayama::Kanayama(const ControlContext& context, Settings settings)
    : context_(context), settings_(settings) {
  context_.validate();
  settings_.validate();
  state_ = std::make_unique<baselines::EstimatedState>(context_);
}

void Kanayama::reset(const Pose& initial_pose) { state_->reset(initial_pose); }

Eigen::Vector2d Kanayama::velocity_command(const Pose& e, const Eigen::Vector2d& ref) const {
  const auto& s = settings_;
  return {ref.x() * std::cos(e.z()) + s.k_x_per_s * e.x(),
          ref.y() + ref.x() * (s.k_y_per_m2 * e.y() + s.k_theta_per_m * std::sin(e.z()))};
}

Status Kanayama::step(const ControlInput& input, ControlOutput& output) noexcept {
  return state_->estimate_then(input, output, [&](const Pose& pose, const Eigen::Vector2d& v) {
    return control(pose, v, input, output);
  });
}

Status Kanayama::control(const Pose& pose, const Eigen::Vector2d& velocity,
                         const ControlInput& input, ControlOutput& output) const noexcept {
  output = ControlOutput{};
  if (!baselines::input_is_finite(pose, velocity, input.reference, 3)) {
    output.status = Status::InvalidInput;
    return output.status;
  }
  const double ts = context_.sample_time_s;
  const Pose e = pose_error_robot_frame(input.reference[0], pose);
  const baselines::ReferenceMotion ref = baselines::reference_motion(input.reference, 0, ts);
  const Eigen::Vector2d command =
      baselines::clamp_velocity(velocity_command(e, ref.velocity), context_.motion);
  const baselines::TorqueStageResult t = baselines::velocity_torque_stage(
      context_.nominal, context_.limits, ts, settings_.velocity_loop_gain, command, velocity,
      ref.acceleration);
  output.tau =
      limit_motion(context_.motion, context_.nominal, ts, velocity, t.tau, context_.limits);
  output.motion_limited = output.tau != t.tau;
  output.tau_ref = t.tau_ref;
  output.tau_feedback = output.tau - output.tau_ref;
  if (!output.tau.allFinite()) {  // only a degenerate setting could get here; fail safe
    output = ControlOutput{};
    output.status = Status::NonFinite;
  }
  return output.status;
}

}  // namespace anpc::control
