// The predictive controller's real-time iteration (docs/control.md): the preparation phase and the
// feedback phase.
#include <algorithm>
#include <cmath>
#include <limits>

#include "anpc/control/predictive_controller.hpp"
#include "predictive_internal.hpp"
#include "small_cholesky.hpp"

namespace anpc::control {

// Real-time iteration (docs/control.md): the preparation phase does everything that does not need
// the measurement at the state predicted for it, so that the feedback phase after the measurement
// costs a prediction without derivatives, J^T r and two triangular solves.
Status PredictiveController::prepare(const ControlInput& next) noexcept {
  prepared_ = false;
  if (settings_.optimizer != Optimizer::RealTimeIteration) return Status::Ok;
  const Eigen::VectorXd& present = estimator_.state();
  if (!predictive_detail::window_usable(next, horizon()) || !next.last_applied.allFinite() ||
      !std::isfinite(next.t_s) || !present.allFinite()) {
    return Status::InvalidInput;
  }
  if (have_previous_) {
    // The state the measurement will be compared with: the present estimate one sample on under
    // the torques applied over it. The feedforward sees its pose as the measured one.
    predictor_.step(present, next.last_applied, z_next_, nullptr, nullptr);
    ControlInput predicted = next;
    predicted.measured_pose = z_next_.head<3>();
    u_ = plan_;  // a second prepare() for another window shifts the same plan
    set_up_horizon(predicted, z_next_);
    linearise();
  } else {
    last_applied_ = next.last_applied;  // the first sample is solved in feedback (see there)
  }
  const std::size_t poses = prepared_window_.size();
  std::copy_n(next.reference.begin(), poses, prepared_window_.begin());
  prepared_t_s_ = next.t_s;
  prepared_ = true;
  return Status::Ok;
}

bool PredictiveController::prepared_for(const ControlInput& input) const noexcept {
  return prepared_ && input.t_s == prepared_t_s_ && input.last_applied == last_applied_ &&
         input.reference.size() >= prepared_window_.size() &&
         std::equal(prepared_window_.begin(), prepared_window_.end(), input.reference.begin());
}

Status PredictiveController::feedback(const ControlInput& input, ControlOutput& output) noexcept {
  if (settings_.optimizer != Optimizer::RealTimeIteration) return step(input, output);
  if (!prepared_for(input)) (void)prepare(input);
  const bool prepared = prepared_;
  prepared_ = false;
  diagnostics_ = {};
  output = ControlOutput{};
  if (!estimate_present_state(input, output, !prepared)) {
    plan_ = u_;
    return output.status;
  }
  const bool filtered = context_.estimator.kind != estimation::EstimatorKind::None;
  ControlInput estimated = input;
  estimated.measured_pose = estimator_.pose();
  const ControlInput& seen = filtered ? estimated : input;
  if (!prepared && have_previous_) {
    // No prepared linearisation (the estimate before this measurement was unusable): linearise
    // at the estimate itself.
    set_up_horizon(seen, estimator_.state());
    linearise();
  }
  z0_ = estimator_.state();
  present_pose_ = z0_.head<3>();
  int iterations = 1;
  if (!have_previous_) {
    // The first sample after a reset has no plan to continue: it is solved to convergence, as
    // GaussNewton would (one step from zero corrections loses the robot in the lemniscate's
    // start, docs/control.md).
    set_up_horizon(seen, estimator_.state());
    iterations = optimise_gauss_newton(std::chrono::steady_clock::now());
  } else {
    iterations = real_time_iteration();
  }
  have_previous_ = true;
  const Status status = finish_step(seen, iterations, output);
  plan_ = u_;
  return status;
}

int PredictiveController::real_time_iteration() {
  // The residuals from the estimate, the gradient through the prepared Jacobian.
  const double cost = predict(u_, Derivatives::None);
  diagnostics_.initial_cost = diagnostics_.final_cost = cost;
  horizon_gradient(gradient_);
  if (!hessian_factored_) return 0;  // non-finite derivatives: no step (as gauss_newton_solve)
  delta_ = -gradient_;
  hold_active(delta_);
  detail::cholesky_solve_in_place(hessian_, delta_);
  u_trial_ = u_ + delta_;
  project(u_trial_);
  delta_ = u_trial_ - u_;
  u_ = u_trial_;
  // No prediction at the new corrections: the cost reported is the Gauss-Newton model's,
  // 1/2 |r + J delta|^2 (the workspace's residuals become the model's).
  residuals_.noalias() += jacobian_ * delta_;
  diagnostics_.final_cost = 0.5 * residuals_.squaredNorm();
  diagnostics_.accepted_iterations = 1;
  diagnostics_.monotone = diagnostics_.final_cost <= cost;
  return 1;
}

}  // namespace anpc::control
