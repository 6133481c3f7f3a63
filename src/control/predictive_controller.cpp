// The predictive controller: its construction, and one step as estimate, set up, solve, finish
// (the horizon problem, the optimisers, the plan and the real-time iteration are in the
// predictive_*.cpp files beside it).
#include "anpc/control/predictive_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "anpc/control/nominal_predictor.hpp"
#include "anpc/plant/kinematics.hpp"
#include "predictive_internal.hpp"

namespace anpc::control {

PredictiveController::PredictiveController(const ControlContext& context,
                                           PredictiveSettings settings, Predictor& predictor,
                                           Feedforward& feedforward)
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

      sample_predictor_(stride_ > 1 && context_.estimator.kind != estimation::EstimatorKind::None
                            ? std::make_unique<NominalPredictor>(NominalPredictor::Settings{
                                  context_.nominal, context_.sample_time_s, 2})
                            : nullptr),
      estimator_(context_.estimator, sample_predictor_ ? *sample_predictor_ : predictor) {
  const int n = settings_.horizon;
  const int p = prediction_steps();
  nz_ = predictor_.state_size();
  predictive_detail::require(nz_ >= 3, "the predictor's state must start with the pose");
  nu_ = 2 * n;
  // A row per term that can be nonzero: the speed errors with a weight, the limits that are set.
  const MotionLimits& m = context_.motion;
  // The paper's optimiser follows eqs. 55-58, which have no speed terms: it keeps the paper's
  // cost (limit_motion still holds the limits on what it applies).
  const bool paper = settings_.optimizer == Optimizer::Paper;
  const bool limit = settings_.motion_limit_weight > 0 && !paper;
  speed_row_[0] = settings_.q_v > 0 && !paper;
  speed_row_[1] = settings_.q_omega > 0 && !paper;
  limit_row_[0] = limit && (m.max_speed_mps < predictive_detail::kInf ||
                            m.max_reverse_speed_mps < predictive_detail::kInf);
  limit_row_[1] = limit && m.max_angular_speed_radps < predictive_detail::kInf;
  extra_rows_ = speed_row_[0] + speed_row_[1] + limit_row_[0] + limit_row_[1];
  rows_per_sample_ = 3 + extra_rows_;
  nr_ = rows_per_sample_ * p + 2 * nu_;  // pose errors (and speeds, limits), effort, rate
  // The weights per step from those per weight_step_s (exactly 1 at Delta = weight_step_s).
  const double per_step = settings_.weight_step_s > 0 ? step_s_ / settings_.weight_step_s : 1.0;
  sq_q_ = std::sqrt(settings_.q * per_step);
  sq_q_v_ = std::sqrt(settings_.q_v * per_step);
  sq_q_omega_ = std::sqrt(settings_.q_omega * per_step);
  sq_limit_ = std::sqrt(settings_.motion_limit_weight * per_step);
  extra_d_pose_.assign(static_cast<std::size_t>(p), Eigen::Matrix<double, 4, 6>::Zero());
  reference_speed_.assign(static_cast<std::size_t>(p), Eigen::Vector2d::Zero());
  sq_q_theta_ = std::sqrt(settings_.q_theta * per_step);
  r_step_ = settings_.r * per_step;
  sq_r_ = std::sqrt(r_step_);
  sq_r_rate_ = std::sqrt(settings_.r_rate / per_step);

  z0_.setZero(nz_);
  present_.setZero(nz_);
  coarse_window_.assign(static_cast<std::size_t>(p) + 2, Pose::Zero());
  states_.setZero(nz_, p + 1);
  b_.assign(static_cast<std::size_t>(p), Eigen::MatrixXd::Zero(nz_, 2));
  sensitivity_.setZero(nz_, nu_);
  sensitivity_next_.setZero(nz_, nu_);
  z_next_.setZero(nz_);
  adjoint_.setZero(nz_);
  adjoint_next_.setZero(nz_);
  tau_ref_.assign(static_cast<std::size_t>(p), Torques::Zero());
  reference_.assign(static_cast<std::size_t>(p) + 1, Pose::Zero());
  u_.setZero(nu_);
  u_trial_.setZero(nu_);
  gradient_.setZero(nu_);
  delta_.setZero(nu_);
  lower_.setConstant(nu_, -predictive_detail::kInf);
  upper_.setConstant(nu_, predictive_detail::kInf);
  active_.assign(static_cast<std::size_t>(nu_), 0);
  residuals_.setZero(nr_);
  jacobian_.setZero(nr_, nu_);
  // The effort and rate rows of the residual Jacobian do not depend on u: written once here
  // (predict() writes only the pose rows), and so is their part of J^T J.
  const int effort = rows_per_sample_ * p;
  const int rate = effort + nu_;
  jacobian_.block(effort, 0, nu_, nu_).diagonal().setConstant(sq_r_);
  for (int i = 0; i < nu_; ++i) {
    jacobian_(rate + i, i) = sq_r_rate_;
    if (i >= 2) jacobian_(rate + i, i - 2) = -sq_r_rate_;
  }
  hessian_constant_ = jacobian_.bottomRows(2 * nu_).transpose() * jacobian_.bottomRows(2 * nu_);
  hessian_.setZero(nu_, nu_);
  prepared_window_.assign(static_cast<std::size_t>(p) + 2, Pose::Zero());
  if (settings_.optimizer == Optimizer::RealTimeIteration) plan_.setZero(nu_);
  // Whether the predictor has an adjoint (the reused J^T J needs one): asked once, at z = 0.
  Torques unused;
  reuse_hessian_ = settings_.optimizer == Optimizer::GaussNewtonReusedHessian &&
                   predictor_.step_adjoint(z0_, Torques::Zero(), adjoint_, adjoint_next_, unused);
}

void PredictiveController::reset(const Pose& initial_pose) {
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
  prepared_ = false;
  plan_.setZero();
  diagnostics_ = {};
}

void PredictiveController::project(Eigen::VectorXd& u) const {
  u = u.cwiseMax(lower_).cwiseMin(upper_);
}

bool PredictiveController::over_budget(std::chrono::steady_clock::time_point start) const {
  if (settings_.time_budget_us <= 0.0) return false;
  const auto elapsed = std::chrono::steady_clock::now() - start;
  return std::chrono::duration<double, std::micro>(elapsed).count() >= settings_.time_budget_us;
}

const Eigen::VectorXd& PredictiveController::present_state() const {
  return sample_predictor_ ? present_ : estimator_.state();
}

ControlInput PredictiveController::coarse(const ControlInput& input) const noexcept {
  if (stride_ == 1) return input;
  ControlInput out = input;
  out.reference = coarse_window_;
  return out;
}

Eigen::Vector2d PredictiveController::present_velocity() const {
  // The mean velocity over the sample that ended, moved to its end by half the acceleration the
  // applied torques give on the catalogue robot (the torques are held, eqs. 8-9).
  // Without it in the predictor's state, from the last two estimated poses (the same pose twice,
  // so zero, on the first step and after a missed sample).
  Eigen::Vector2d mean;
  if (!predictor_.mean_velocity(z0_, last_applied_, mean, nullptr)) {
    mean = predictive_detail::sample_speed(previous_pose_, z0_.head<3>(), context_.sample_time_s)
               .value;
    return mean + 0.5 * context_.sample_time_s *
                      plant::accelerations_for_torques(context_.nominal, last_applied_);
  }
  // The predictor's mean is over its own step.
  return mean + 0.5 * step_s_ * plant::accelerations_for_torques(context_.nominal, last_applied_);
}

void PredictiveController::limit_motion(ControlOutput& output) const noexcept {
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

bool PredictiveController::estimate_present_state(const ControlInput& input, ControlOutput& output,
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
    if (present_state().allFinite()) z0_ = present_state();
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

bool PredictiveController::estimate_and_set_up(const ControlInput& input, ControlOutput& output,
                                               ControlInput& seen) noexcept {
  if (!estimate_present_state(input, output, true)) return false;
  // The feedforward and its adaptation see the estimated pose.
  seen = input;
  if (context_.estimator.kind != estimation::EstimatorKind::None) {
    seen.measured_pose = estimator_.pose();
  }
  set_up_horizon(seen, present_state());
  return true;
}

int PredictiveController::solve(std::chrono::steady_clock::time_point start) {
  switch (settings_.optimizer) {
    case Optimizer::GaussNewton:
    case Optimizer::GaussNewtonReusedHessian:
      return optimise_gauss_newton(start);
    case Optimizer::Gradient:
      return optimise_gradient(start);
    case Optimizer::Paper:
      return optimise_paper(start);
    case Optimizer::RealTimeIteration:
      break;  // feedback()
  }
  return 0;
}

Status PredictiveController::step(const ControlInput& input, ControlOutput& output) noexcept {
  if (settings_.optimizer == Optimizer::RealTimeIteration) return feedback(input, output);
  const auto start = std::chrono::steady_clock::now();
  diagnostics_ = {};
  output = ControlOutput{};
  ControlInput seen;
  if (!estimate_and_set_up(input, output, seen)) return output.status;
  const int iterations = solve(start);
  have_previous_ = true;
  return finish_step(seen, iterations, output);
}

Status PredictiveController::finish_step(const ControlInput& seen, int iterations,
                                         ControlOutput& output) noexcept {
  const int n = settings_.horizon;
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
  output.tau_ref = tau_ref_[0].allFinite() ? tau_ref_[0] : Torques::Zero();
  output.tau_feedback = u_.segment<2>(2 * applied);
  if (stride_ > 1 && prediction_steps() > 1 && tau_ref_[1].allFinite()) {
    // The feedforward's step torques are a smooth torque's means over each step, which belong
    // to the steps' middles; the sample that starts is the first 1/m of step 0. Its feedforward
    // is the line through the first two means at the sample's middle, tau_ref(0) - (tau_ref(1)
    // - tau_ref(0)) (1 - 1/m) / 2: held, it would reach the robot (Delta - Ts) / 2 late. Only
    // the feedforward, which no measurement feeds back into (the plan's corrections moved so
    // make a loop with the rate weight that grows: docs/control.md).
    output.tau_ref -= (0.5 * (1.0 - 1.0 / stride_)) * (tau_ref_[1] - output.tau_ref);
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
  if ((seen.reference[0].head<2>() - output.estimated_pose.head<2>()).norm() <=
      settings_.adapt_hold_error_m) {
    reached_reference_ = true;
  }
  hold_adaptation_ =
      (settings_.adapt_hold_at_limits &&
       (output.motion_limited || at_limit(output.tau.x(), context_.limits.max_abs_right_Nm) ||
        at_limit(output.tau.y(), context_.limits.max_abs_left_Nm))) ||
      !reached_reference_;
  feedforward_.adapt(coarse(seen), output.tau);
  return status;
}

}  // namespace anpc::control
