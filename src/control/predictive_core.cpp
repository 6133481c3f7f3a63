// What the predictive controllers share (predictive_core.hpp): the estimate, the set-up of the
// horizon with its warm start, the plan between samples and the end of a step.
#include "predictive_core.hpp"

#include <algorithm>
#include <cmath>

#include "anpc/control/motion_limits.hpp"
#include "anpc/control/nominal_predictor.hpp"
#include "anpc/plant/kinematics.hpp"
#include "predictive_internal.hpp"

namespace anpc::control::detail {

PredictiveCore::PredictiveCore(const ControlContext& context, const PredictiveSettings& settings,
                               Predictor& predictor, Feedforward& feedforward)
    : context_(context),
      settings_(settings),
      predictor_(predictor),
      feedforward_(feedforward),
      stride_([&] {
        context_.validate();
        settings_.validate(context_.sample_time_s);
        return settings_.stride(context_.sample_time_s);
      }()),
      step_s_(settings_.step_s(context_.sample_time_s)),
      // The real-time iteration's one Gauss-Newton step a sample needs the speed weights'
      // damping after the start too: at a third of them the paper's lemniscate at N = 1 rings.
      // So does a plan from a late pose, which the estimator extrapolates through the model: the
      // weights damp the plan's answer to the extrapolation's error (docs/control.md).
      speed_weight_after_start_(settings_.optimizer == Optimizer::RealTimeIteration ||
                                        context_.estimator.delay_samples > 0
                                    ? 1.0
                                    : settings_.speed_weight_after_start),
      sample_predictor_(stride_ > 1 && context_.estimator.kind != estimation::EstimatorKind::None
                            ? std::make_unique<NominalPredictor>(NominalPredictor::Settings{
                                  context_.nominal, context_.sample_time_s, 2})
                            : nullptr),
      estimator_(context_.estimator, sample_predictor_ ? *sample_predictor_ : predictor),
      problem_(context_, settings_, predictor) {
  const int p = prediction_steps();
  present_.setZero(problem_.state_size());
  coarse_window_.assign(static_cast<std::size_t>(p) + 2, Pose::Zero());
  u_.setZero(problem_.corrections());
}

void PredictiveCore::reset(const Pose& initial_pose) {
  estimator_.reset(initial_pose);
  if (sample_predictor_) {
    predictor_.reset(initial_pose);
    predictor_.current_state(present_);
  }
  feedforward_.reset(initial_pose);
  u_.setZero();
  last_applied_.setZero();
  have_previous_ = false;
  pose_gap_ = false;
  missed_samples_ = 0;
  hold_adaptation_ = true;  // no step has driven the first sample: nothing in it to learn
  reached_reference_ = false;
  start_over_ = false;
  diagnostics_ = {};
}

const Eigen::VectorXd& PredictiveCore::present_state() const {
  return sample_predictor_ ? present_ : estimator_.state();
}

ControlInput PredictiveCore::coarse(const ControlInput& input) const noexcept {
  if (stride_ == 1) return input;
  ControlInput out = input;
  out.reference = coarse_window_;
  return out;
}

ControlInput PredictiveCore::seen(const ControlInput& input) const noexcept {
  ControlInput out = input;
  if (context_.estimator.kind != estimation::EstimatorKind::None) {
    out.measured_pose = estimator_.pose();
  }
  return out;
}

Eigen::Vector2d PredictiveCore::present_velocity() const {
  // The mean velocity over the sample that ended, moved to its end by half the acceleration the
  // applied torques give on the catalogue robot (the torques are held, eqs. 8-9).
  // Without it in the predictor's state, from the last two estimated poses (the same pose twice,
  // so zero, on the first step and after a missed sample).
  const Eigen::VectorXd& z0 = problem_.present_state();
  Eigen::Vector2d mean;
  if (!predictor_.mean_velocity(z0, last_applied_, mean, nullptr)) {
    mean =
        predictive_detail::sample_speed(previous_pose_, z0.head<3>(), context_.sample_time_s).value;
    return mean + 0.5 * context_.sample_time_s *
                      plant::accelerations_for_torques(context_.nominal, last_applied_);
  }
  // The predictor's mean is over its own step.
  return mean + 0.5 * step_s_ * plant::accelerations_for_torques(context_.nominal, last_applied_);
}

void PredictiveCore::limit_motion(ControlOutput& output) const noexcept {
  if (!context_.motion.active()) return;
  const Torques limited =
      control::limit_motion(context_.motion, context_.nominal, context_.sample_time_s,
                            present_velocity(), output.tau, context_.limits);
  if (limited != output.tau) {
    output.motion_limited = true;
    output.tau_feedback = limited - output.tau_ref;  // not a sum: tau may be huge
    output.tau = limited;
  }
}

bool PredictiveCore::estimate_present_state(const ControlInput& input, ControlOutput& output,
                                            bool shift_plan) noexcept {
  const bool reference_ok = predictive_detail::window_usable(input, horizon());
  // The estimate of the present state. Without a filter, a lost pose leaves none: the predictor
  // coasts on its model so that the next measurement meets the right sample.
  predictor_.hold_adaptation(hold_adaptation_);
  const Status estimate = estimator_.update(input.measurement(), input.last_applied);
  if (sample_predictor_) {
    // The predictor at its step learns the filtered pose at every sample (its phases).
    predictor_.observe(estimator_.pose(), input.last_applied);
    predictor_.current_state(present_);
  }
  const bool filtered = context_.estimator.kind != estimation::EstimatorKind::None;
  const bool estimate_ok = filtered
                               ? estimate != Status::NonFinite && estimator_.state().allFinite()
                               : input.measured_pose.allFinite();
  if (!reference_ok || !estimate_ok || !input.last_applied.allFinite() ||
      !std::isfinite(input.t_s)) {
    // No optimisation on garbage: the last plan's next sample is applied open loop, for as many
    // samples as the plan reaches; then zero torque. The speed limits see the present estimate.
    if (present_state().allFinite()) problem_.set_present(present_state());
    if (input.last_applied.allFinite()) last_applied_ = input.last_applied;
    pose_gap_ = true;
    hold_last_plan(output, shift_plan);
    output.estimated_pose = estimator_.pose();
    output.status = Status::InvalidInput;
    return false;
  }
  missed_samples_ = 0;
  return true;
}

bool PredictiveCore::estimate_and_set_up(const ControlInput& input, ControlOutput& output,
                                         ControlInput& seen_input) noexcept {
  if (!estimate_present_state(input, output, true)) return false;
  // The feedforward and its adaptation see the estimated pose.
  seen_input = seen(input);
  set_up_horizon(seen_input, present_state());
  return true;
}

void PredictiveCore::set_up_horizon(const ControlInput& input, const Eigen::VectorXd& z0) noexcept {
  for (std::size_t i = 0; i < coarse_window_.size(); ++i) {
    coarse_window_[i] = input.reference[i * static_cast<std::size_t>(stride_)];
  }
  problem_.set_speed_weight_scale(start_over_ ? speed_weight_after_start_ : 1.0);
  problem_.set_up(coarse(input), z0, feedforward_);
  last_applied_ = input.last_applied;
  // The last step's pose, unless a sample was missed since (then none: a speed over two samples
  // is not one over one).
  previous_pose_ = have_previous_ && !pose_gap_ ? present_pose_ : Pose(z0.head<3>());
  present_pose_ = z0.head<3>();
  pose_gap_ = false;
  // Warm start: the last solution moved on by one sample.
  if (settings_.warm_start && have_previous_) {
    shift_plan(false);
  } else {
    u_.setZero();
  }
  if (!u_.allFinite()) u_.setZero();
  problem_.project(u_);
}

void PredictiveCore::shift_plan(bool reference_too) noexcept {
  const int n = settings_.horizon;
  if (stride_ == 1) {
    for (int i = 0; i + 1 < n; ++i) u_.segment<2>(2 * i) = u_.segment<2>(2 * i + 2);
    if (!reference_too) return;
    problem_.shift_reference_torques(stride_);
    u_.segment<2>(2 * (n - 1)).setZero();
    return;
  }
  const double f = 1.0 / stride_;
  for (int i = 0; i + 1 < n; ++i) {
    u_.segment<2>(2 * i) += f * (u_.segment<2>(2 * i + 2) - u_.segment<2>(2 * i));
  }
  if (!reference_too) return;
  problem_.shift_reference_torques(stride_);
}

void PredictiveCore::hold_last_plan(ControlOutput& output, bool shift) noexcept {
  const int steps = prediction_steps();
  ++missed_samples_;
  if (!have_previous_ || missed_samples_ >= steps * stride_ ||
      settings_.apply != ApplyRule::First) {
    return;
  }
  // Shift the plan by one sample: element 0 is now the sample that starts (the real-time
  // iteration's prepare() has shifted it and set tau_ref for this sample's window already).
  if (shift) shift_plan(true);
  const Torques tau_ref = problem_.reference_torques()[0];
  const Torques tau_feedback = u_.segment<2>(0);
  const Torques tau = context_.limits.clamp(tau_ref + tau_feedback);
  if (!tau.allFinite()) return;
  output.tau_ref = tau_ref;
  output.tau_feedback = tau_feedback;
  output.tau = tau;
  limit_motion(output);
}

Status PredictiveCore::finish_step(const ControlInput& seen_input, int iterations,
                                   ControlOutput& output) noexcept {
  const int n = settings_.horizon;
  const std::vector<Torques>& tau_ref = problem_.reference_torques();
  Status status = Status::Ok;
  if (!u_.allFinite() || !std::isfinite(diagnostics_.final_cost)) {
    u_.setZero();
    status = Status::NonFinite;
  } else if (diagnostics_.stopped_on_budget) {
    status = Status::TimeBudget;
  } else if (iterations >= settings_.max_iterations && settings_.max_iterations > 0 &&
             settings_.optimizer != Optimizer::Paper &&
             settings_.optimizer != Optimizer::RealTimeIteration) {
    status = Status::MaxIterations;
  }
  const int applied = settings_.apply == ApplyRule::First ? 0 : n - 1;
  output.tau_ref = tau_ref[0].allFinite() ? tau_ref[0] : Torques::Zero();
  output.tau_feedback = u_.segment<2>(2 * applied);
  if (stride_ > 1 && prediction_steps() > 1 && tau_ref[1].allFinite()) {
    // The feedforward's step torques are a smooth torque's means over each step, which belong
    // to the steps' middles; the sample that starts is the first 1/m of step 0. Its feedforward
    // is the line through the first two means at the sample's middle, tau_ref(0) - (tau_ref(1)
    // - tau_ref(0)) (1 - 1/m) / 2: held, it would reach the robot (Delta - Ts) / 2 late. Only
    // the feedforward, which no measurement feeds back into (the plan's corrections moved so
    // make a loop with the rate weight that grows: docs/control.md).
    output.tau_ref -= (0.5 * (1.0 - 1.0 / stride_)) * (tau_ref[1] - output.tau_ref);
  }
  output.tau = context_.limits.clamp(output.tau_ref + output.tau_feedback);
  limit_motion(output);
  if (!output.tau.allFinite()) {
    output.tau.setZero();
    status = Status::NonFinite;
  }
  output.iterations = iterations;
  output.estimated_pose = estimator_.pose();
  output.cost = diagnostics_.final_cost;
  output.status = status;
  const auto at_limit = [](double tau, double limit) {
    return std::isfinite(limit) && std::abs(tau) >= limit * (1.0 - 1e-9);
  };
  // The start's transient lasts until the robot first comes within adapt_hold_error_m of the
  // reference; a large error later is the plant's change, which the model has to learn.
  const double distance =
      (seen_input.reference[0].head<2>() - output.estimated_pose.head<2>()).norm();
  if (distance <= settings_.adapt_hold_error_m) reached_reference_ = true;
  if (distance <= settings_.start_radius_m) start_over_ = true;
  hold_adaptation_ =
      (settings_.adapt_hold_at_limits &&
       (output.motion_limited || at_limit(output.tau.x(), context_.limits.max_abs_right_Nm) ||
        at_limit(output.tau.y(), context_.limits.max_abs_left_Nm))) ||
      !reached_reference_;
  feedforward_.adapt(coarse(seen_input), output.tau);
  return status;
}

}  // namespace anpc::control::detail
