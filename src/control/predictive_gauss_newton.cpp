// The predictive controller's Gauss-Newton / Levenberg-Marquardt optimiser on the horizon problem,
// with the active set of the torque limits and the reused-Hessian variant.
#include <algorithm>
#include <cmath>
#include <limits>

#include "anpc/control/predictive_controller.hpp"
#include "predictive_internal.hpp"
#include "small_cholesky.hpp"

namespace anpc::control {

// What the Gauss-Newton iterations carry from one to the next: where the workspace's prediction,
// derivatives and J^T J were taken, and the iteration's trial.
struct PredictiveController::GaussNewtonIterate {
  double cost = 0.0;                               // J1 at u_
  bool derivatives_at_u = true;                    // jacobian_ and gradient_ are u_'s
  bool prediction_at_u = true;                     // states_ and residuals_ are u_'s
  bool hessian_at_u = false;                       // hessian_ holds the factor of J^T J at u_
  bool have_hessian = false;                       // ... at u_ or at an earlier point of this step
  double last_decrease = predictive_detail::kInf;  // what the last accepted iteration lowered J1 by
  bool last = false;         // this iteration is the last (see gauss_newton_solve)
  bool first_trial = false;  // the line search accepted the full step
  double trial_cost = 0.0;   // J1 at u_trial_
  bool at_bounds = false;    // the last step held a correction or the bounds cut it
};

// Levenberg-Marquardt on the residuals. With reuse_hessian_ the first iteration's J^T J (and its
// factor) serves the later ones, whose gradient comes from the adjoint at the prediction each
// trial already made: an iteration costs a prediction and a backward pass instead of a
// prediction with 2N forward directions. When such a step fails, J is formed anew at u.
int PredictiveController::optimise_gauss_newton(std::chrono::steady_clock::time_point start) {
  GaussNewtonIterate it;
  it.cost = predict(u_, Derivatives::Full);
  diagnostics_.initial_cost = it.cost;
  horizon_gradient(gradient_);
  int iterations = 0;
  for (; iterations < settings_.max_iterations; ++iterations) {
    if (over_budget(start)) {
      diagnostics_.stopped_on_budget = true;
      break;
    }
    gauss_newton_linearise(it);
    gauss_newton_solve(it, iterations);
    if (!gauss_newton_line_search(it)) {
      if (it.hessian_at_u) {
        // Against bounds the projected step may climb where a shorter, more gradient-like one
        // descends: more damping, and again from u_ (a new active set with it).
        const bool retry = it.at_bounds && damping_ < 1e6;
        damping_ = std::min(damping_ * 10.0, 1e6);
        if (!retry) break;
        it.have_hessian = false;
        continue;
      }
      it.have_hessian = false;  // a J^T J from an earlier point does not fit u_: form it there
      continue;
    }
    if (gauss_newton_accept(it)) {
      ++iterations;
      break;
    }
  }
  // The prediction left in the workspace is that of the returned corrections.
  if (!it.prediction_at_u) it.cost = predict(u_, Derivatives::None);
  diagnostics_.final_cost = it.cost;
  return iterations;
}

void PredictiveController::gauss_newton_linearise(GaussNewtonIterate& it) {
  if (it.have_hessian && reuse_hessian_) return;
  if (!it.derivatives_at_u) {
    it.cost = predict(u_, Derivatives::Full);
    horizon_gradient(gradient_);
    it.prediction_at_u = it.derivatives_at_u = true;
  }
  factor_hessian();
  it.hessian_at_u = it.have_hessian = true;
}

void PredictiveController::linearise() {
  (void)predict(u_, Derivatives::Full);
  horizon_gradient(gradient_);  // the active set of the torque bounds needs it
  factor_hessian();
}

void PredictiveController::hold_active(Eigen::VectorXd& rhs) const noexcept {
  for (int a = 0; a < nu_; ++a) {
    if (active_[static_cast<std::size_t>(a)]) rhs[a] = 0.0;
  }
}

void PredictiveController::gauss_newton_solve(GaussNewtonIterate& it, int iteration) {
  delta_ = -gradient_;
  hold_active(delta_);
  if (hessian_factored_) {
    detail::cholesky_solve_in_place(hessian_, delta_);
  } else {
    // The damped J^T J is positive definite whenever it is finite (the damping is > 0): the
    // factor fails only on non-finite derivatives. No step then; the step ends with the
    // corrections it had and more damping for the next.
    delta_.setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  // The last iteration needs no derivatives at its trial: the one the bound allows, or one
  // whose full step the Gauss-Newton model, J ~ J(u) + g^T d + 1/2 d^T H d, says lowers J by
  // less than the tolerance (1/2 g^T H^-1 g, with the damped H).
  it.last = iteration + 1 == settings_.max_iterations ||
            -0.5 * gradient_.dot(delta_) < settings_.tolerance * it.cost;
}

bool PredictiveController::gauss_newton_line_search(GaussNewtonIterate& it) {
  // With a J^T J from an earlier point, a failed full step means it does not fit u_: no line
  // search on it, a new one instead.
  const int searches = it.hessian_at_u ? 12 : 1;
  if (!delta_.allFinite()) return false;
  double alpha = 1.0;
  for (int search = 0; search < searches; ++search, alpha *= 0.5) {
    u_trial_ = u_ + alpha * delta_;
    if (search == 0) {
      it.at_bounds = any_held_ || (u_trial_.array() < lower_.array()).any() ||
                     (u_trial_.array() > upper_.array()).any();
    }
    project(u_trial_);
    // Without reuse the full step is nearly always taken: predict it with the derivatives the
    // next iteration needs, instead of predicting it again once accepted.
    const bool full = search == 0 && !reuse_hessian_ && !it.last;
    it.trial_cost = predict(u_trial_, full ? Derivatives::Full : Derivatives::None);
    it.prediction_at_u = it.derivatives_at_u = false;
    if (std::isfinite(it.trial_cost) && it.trial_cost < it.cost) {
      it.first_trial = search == 0;
      return true;
    }
  }
  return false;
}

bool PredictiveController::gauss_newton_accept(GaussNewtonIterate& it) {
  damping_ = std::max(damping_ * 0.3, 1e-9);
  const double decrease = (it.cost - it.trial_cost) / std::max(it.cost, 1e-300);
  // A J^T J from an earlier point is kept while it converges fast: while each iteration
  // lowers J by at most a tenth of what the one before did. Slower, and the next forms it anew.
  if (!it.hessian_at_u && it.cost - it.trial_cost > 0.1 * it.last_decrease) {
    it.have_hessian = false;
  }
  it.last_decrease = it.cost - it.trial_cost;
  u_ = u_trial_;
  it.cost = it.trial_cost;
  it.prediction_at_u = true;
  it.derivatives_at_u = !reuse_hessian_ && it.first_trial && !it.last;
  it.hessian_at_u = false;
  ++diagnostics_.accepted_iterations;
  if (it.last || decrease < settings_.tolerance) return true;
  if (it.derivatives_at_u) {
    horizon_gradient(gradient_);
  } else if (reuse_hessian_) {
    (void)adjoint_gradient(u_, gradient_);  // the predictor has one (see the constructor)
  }
  return false;
}

}  // namespace anpc::control
