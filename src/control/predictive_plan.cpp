// The predictive controller's plan between samples: the warm start moved on by a sample, and the
// last plan held over a sample whose input is unusable.
#include "anpc/control/predictive_controller.hpp"

namespace anpc::control {

void PredictiveController::shift_plan(bool hold) noexcept {
  const int n = settings_.horizon;
  if (stride_ == 1) {
    for (int i = 0; i + 1 < n; ++i) u_.segment<2>(2 * i) = u_.segment<2>(2 * i + 2);
    if (!hold) return;
    for (int i = 0; i + 1 < prediction_steps(); ++i) {
      tau_ref_[static_cast<std::size_t>(i)] = tau_ref_[static_cast<std::size_t>(i) + 1];
    }
    u_.segment<2>(2 * (n - 1)).setZero();
    return;
  }
  const double f = 1.0 / stride_;
  for (int i = 0; i + 1 < n; ++i) {
    u_.segment<2>(2 * i) += f * (u_.segment<2>(2 * i + 2) - u_.segment<2>(2 * i));
  }
  if (!hold) return;
  for (int i = 0; i + 1 < prediction_steps(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    tau_ref_[k] += f * (tau_ref_[k + 1] - tau_ref_[k]);
  }
}

void PredictiveController::hold_last_plan(ControlOutput& output, bool shift) noexcept {
  const int steps = prediction_steps();
  ++missed_samples_;
  if (!have_previous_ || missed_samples_ >= steps * stride_ ||
      settings_.apply != ApplyRule::First) {
    return;
  }
  // Shift the plan by one sample: element 0 is now the sample that starts (prepare() has shifted
  // it and set tau_ref for this sample's window already).
  if (shift) shift_plan(true);
  const Torques tau_ref = tau_ref_[0];
  const Torques tau_feedback = u_.segment<2>(0);
  const Torques tau = context_.limits.clamp(tau_ref + tau_feedback);
  if (!tau.allFinite()) return;
  output.tau_ref = tau_ref;
  output.tau_feedback = tau_feedback;
  output.tau = tau;
  limit_motion(output);
}

}  // namespace anpc::control
