// Gauss-Newton / Levenberg-Marquardt on the horizon problem (horizon_solvers.hpp): the active set
// of the torque bounds, the reused J^T J, and the real-time iteration's single step.
#include <algorithm>
#include <cmath>
#include <limits>

#include "horizon_solvers.hpp"
#include "predictive_internal.hpp"
#include "small_cholesky.hpp"

namespace anpc::control::detail {

// What the Gauss-Newton iterations carry from one to the next: the problem and corrections being
// solved, where the problem's last evaluation, derivatives and J^T J were taken, and the
// iteration's trial.
struct GaussNewtonSolver::Iterate {
  HorizonProblem& problem;
  Eigen::VectorXd& u;
  PredictiveDiagnostics& diagnostics;
  double cost = 0.0;                               // J1 at u
  bool derivatives_at_u = true;                    // the Jacobian and gradient_ are u's
  bool prediction_at_u = true;                     // the residuals are u's
  bool hessian_at_u = false;                       // hessian_ holds the factor of J^T J at u
  bool have_hessian = false;                       // ... at u or at an earlier point of this step
  double last_decrease = predictive_detail::kInf;  // what the last accepted iteration lowered J1 by
  bool last = false;                               // this iteration is the last (see solve_step)
  bool first_trial = false;                        // the line search accepted the full step
  double trial_cost = 0.0;                         // J1 at u_trial_
  bool at_bounds = false;  // the last step held a correction or the bounds cut it
};

GaussNewtonSolver::GaussNewtonSolver(const PredictiveSettings& settings, bool reuse_hessian)
    : settings_(settings), reuse_hessian_(reuse_hessian) {
  const int nu = 2 * settings.horizon;
  u_trial_.setZero(nu);
  gradient_.setZero(nu);
  delta_.setZero(nu);
  hessian_.setZero(nu, nu);
  active_.assign(static_cast<std::size_t>(nu), 0);
}

// Levenberg-Marquardt on the residuals. With reuse_hessian_ the first iteration's J^T J (and its
// factor) serves the later ones, whose gradient comes from the adjoint at the prediction each
// trial already made: an iteration costs a prediction and a backward pass instead of a
// prediction with 2N forward directions. When such a step fails, J is formed anew at u.
int GaussNewtonSolver::solve(HorizonProblem& problem, Eigen::VectorXd& u,
                             PredictiveDiagnostics& diagnostics,
                             std::chrono::steady_clock::time_point step_start) noexcept {
  Iterate it{problem, u, diagnostics};
  it.cost = problem.evaluate(u, HorizonProblem::Derivatives::Full);
  diagnostics.initial_cost = it.cost;
  problem.gradient(gradient_);
  int iterations = 0;
  for (; iterations < settings_.max_iterations; ++iterations) {
    if (stop_on_budget(settings_.time_budget_us, step_start, diagnostics)) break;
    linearise_at(it);
    solve_step(it, iterations);
    if (!line_search(it)) {
      if (it.hessian_at_u) {
        // Against bounds the projected step may climb where a shorter, more gradient-like one
        // descends: more damping, and again from u (a new active set with it).
        const bool retry = it.at_bounds && damping_ < 1e6;
        damping_ = std::min(damping_ * 10.0, 1e6);
        if (!retry) break;
        it.have_hessian = false;
        continue;
      }
      it.have_hessian = false;  // a J^T J from an earlier point does not fit u: form it there
      continue;
    }
    if (accept(it)) {
      ++iterations;
      break;
    }
  }
  // The evaluation left in the problem is that of the returned corrections.
  if (!it.prediction_at_u) it.cost = problem.evaluate(u, HorizonProblem::Derivatives::None);
  diagnostics.final_cost = it.cost;
  return iterations;
}

void GaussNewtonSolver::linearise_at(Iterate& it) {
  if (it.have_hessian && reuse_hessian_) return;
  if (!it.derivatives_at_u) {
    it.cost = it.problem.evaluate(it.u, HorizonProblem::Derivatives::Full);
    it.problem.gradient(gradient_);
    it.prediction_at_u = it.derivatives_at_u = true;
  }
  factor_hessian(it.problem, it.u);
  it.hessian_at_u = it.have_hessian = true;
}

void GaussNewtonSolver::linearise(HorizonProblem& problem, const Eigen::VectorXd& u) noexcept {
  (void)problem.evaluate(u, HorizonProblem::Derivatives::Full);
  problem.gradient(gradient_);  // the active set of the torque bounds needs it
  factor_hessian(problem, u);
}

void GaussNewtonSolver::hold_active(Eigen::VectorXd& rhs) const noexcept {
  for (Eigen::Index a = 0; a < rhs.size(); ++a) {
    if (active_[static_cast<std::size_t>(a)]) rhs[a] = 0.0;
  }
}

void GaussNewtonSolver::solve_step(Iterate& it, int iteration) {
  delta_ = -gradient_;
  hold_active(delta_);
  if (hessian_factored_) {
    cholesky_solve_in_place(hessian_, delta_);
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

bool GaussNewtonSolver::line_search(Iterate& it) {
  // With a J^T J from an earlier point, a failed full step means it does not fit u: no line
  // search on it, a new one instead.
  const int searches = it.hessian_at_u ? 12 : 1;
  if (!delta_.allFinite()) return false;
  const Eigen::VectorXd& lower = it.problem.lower_bounds();
  const Eigen::VectorXd& upper = it.problem.upper_bounds();
  double alpha = 1.0;
  for (int search = 0; search < searches; ++search, alpha *= 0.5) {
    u_trial_ = it.u + alpha * delta_;
    if (search == 0) {
      it.at_bounds = any_held_ || (u_trial_.array() < lower.array()).any() ||
                     (u_trial_.array() > upper.array()).any();
    }
    it.problem.project(u_trial_);
    // Without reuse the full step is nearly always taken: predict it with the derivatives the
    // next iteration needs, instead of predicting it again once accepted.
    const bool full = search == 0 && !reuse_hessian_ && !it.last;
    it.trial_cost = it.problem.evaluate(
        u_trial_, full ? HorizonProblem::Derivatives::Full : HorizonProblem::Derivatives::None);
    it.prediction_at_u = it.derivatives_at_u = false;
    if (std::isfinite(it.trial_cost) && it.trial_cost < it.cost) {
      it.first_trial = search == 0;
      return true;
    }
  }
  return false;
}

bool GaussNewtonSolver::accept(Iterate& it) {
  damping_ = std::max(damping_ * 0.3, 1e-9);
  const double decrease = (it.cost - it.trial_cost) / std::max(it.cost, 1e-300);
  // A J^T J from an earlier point is kept while it converges fast: while each iteration
  // lowers J by at most a tenth of what the one before did. Slower, and the next forms it anew.
  if (!it.hessian_at_u && it.cost - it.trial_cost > 0.1 * it.last_decrease) {
    it.have_hessian = false;
  }
  it.last_decrease = it.cost - it.trial_cost;
  it.u = u_trial_;
  it.cost = it.trial_cost;
  it.prediction_at_u = true;
  it.derivatives_at_u = !reuse_hessian_ && it.first_trial && !it.last;
  it.hessian_at_u = false;
  ++it.diagnostics.accepted_iterations;
  if (it.last || decrease < settings_.tolerance) return true;
  if (it.derivatives_at_u) {
    it.problem.gradient(gradient_);
  } else if (reuse_hessian_ && !it.problem.adjoint_gradient(it.u, gradient_)) {
    // A problem through a predictor without the adjoint make_horizon_solver found: the gradient
    // from a full evaluation instead.
    it.cost = it.problem.evaluate(it.u, HorizonProblem::Derivatives::Full);
    it.problem.gradient(gradient_);
    it.derivatives_at_u = true;
  }
  return false;
}

void GaussNewtonSolver::factor_hessian(const HorizonProblem& problem,
                                       const Eigen::VectorXd& u) noexcept {
  // J^T J: the pose rows (with the speed and limit rows of each sample) change with u, the
  // effort and rate rows do not. Column a of the pose rows is zero above sample a / 2's rows
  // (u_a acts from pose a / 2 + 1 on, so on sample a / 2's speed): the lower triangle
  // over the nonzero rows only. Then the damping, and the Cholesky factor in its place.
  const Eigen::MatrixXd& jacobian = problem.residual_jacobian();
  const Eigen::MatrixXd& constant = problem.constant_hessian();
  const Eigen::VectorXd& lower = problem.lower_bounds();
  const Eigen::VectorXd& upper = problem.upper_bounds();
  const int nu = problem.corrections();
  const int rows_per_sample = problem.rows_per_sample();
  const int pose_rows = rows_per_sample * problem.steps();
  for (int a = 0; a < nu; ++a) {
    const int first = rows_per_sample * (a / 2);
    const auto column = jacobian.col(a).segment(first, pose_rows - first);
    for (int b = a; b < nu; ++b) {
      const int from = rows_per_sample * (b / 2);
      hessian_(b, a) =
          column.tail(pose_rows - from).dot(jacobian.col(b).segment(from, pose_rows - from)) +
          constant(b, a);
    }
    hessian_(a, a) += damping_ * (1.0 + hessian_(a, a));
  }
  // The active set: a correction at its bound whose descent direction points beyond it is held
  // there; its row and column of the system become the identity's, so the solve gives it no
  // step and the others the Newton step of the reduced problem.
  any_held_ = false;
  for (int a = 0; a < nu; ++a) {
    const bool held =
        (u[a] <= lower[a] && gradient_[a] > 0.0) || (u[a] >= upper[a] && gradient_[a] < 0.0);
    active_[static_cast<std::size_t>(a)] = held;
    if (!held) continue;
    any_held_ = true;
    hessian_.row(a).head(a).setZero();
    hessian_.col(a).tail(nu - a).setZero();
    hessian_(a, a) = 1.0;
  }
  hessian_factored_ = cholesky_in_place(hessian_);
}

int GaussNewtonSolver::real_time_step(HorizonProblem& problem, Eigen::VectorXd& u,
                                      PredictiveDiagnostics& diagnostics) noexcept {
  // The residuals from the estimate, the gradient through the prepared Jacobian.
  const double cost = problem.evaluate(u, HorizonProblem::Derivatives::None);
  diagnostics.initial_cost = diagnostics.final_cost = cost;
  problem.gradient(gradient_);
  if (!hessian_factored_) return 0;  // non-finite derivatives: no step (as solve_step)
  delta_ = -gradient_;
  hold_active(delta_);
  cholesky_solve_in_place(hessian_, delta_);
  u_trial_ = u + delta_;
  problem.project(u_trial_);
  delta_ = u_trial_ - u;
  u = u_trial_;
  // No prediction at the new corrections: the cost reported is the Gauss-Newton model's,
  // 1/2 |r + J delta|^2.
  model_residuals_ = problem.residuals();
  model_residuals_.noalias() += problem.residual_jacobian() * delta_;
  diagnostics.final_cost = 0.5 * model_residuals_.squaredNorm();
  diagnostics.accepted_iterations = 1;
  diagnostics.monotone = diagnostics.final_cost <= cost;
  return 1;
}

}  // namespace anpc::control::detail
