// The descent optimisers of the horizon problem (horizon_solvers.hpp): the exact gradient with a
// backtracking step, and the paper's gradient descent of eqs. 53-58.
#include <algorithm>
#include <cmath>
#include <limits>

#include "horizon_solvers.hpp"
#include "predictive_internal.hpp"

namespace anpc::control::detail {

GradientSolver::GradientSolver(const PredictiveSettings& settings) : settings_(settings) {
  u_trial_.setZero(2 * settings.horizon);
  gradient_.setZero(2 * settings.horizon);
}

int GradientSolver::solve(HorizonProblem& problem, Eigen::VectorXd& u,
                          PredictiveDiagnostics& diagnostics,
                          std::chrono::steady_clock::time_point step_start) noexcept {
  double cost = problem.evaluate(u, HorizonProblem::Derivatives::Full);
  diagnostics.initial_cost = cost;
  problem.gradient(gradient_);
  // A first step from the curvature scale |J|_F^2 / (2N), then backtracking and growth.
  const double curvature = problem.residual_jacobian().squaredNorm() / problem.corrections();
  step_size_ = curvature > 0 ? 1.0 / curvature : 1.0;
  int iterations = 0;
  for (; iterations < settings_.max_iterations; ++iterations) {
    if (stop_on_budget(settings_.time_budget_us, step_start, diagnostics)) break;
    bool accepted = false;
    double trial_cost = cost;
    double alpha = step_size_;
    for (int search = 0; search < 20; ++search, alpha *= 0.5) {
      u_trial_ = u - alpha * gradient_;
      problem.project(u_trial_);
      trial_cost = problem.evaluate(u_trial_, HorizonProblem::Derivatives::None);
      // Armijo on the projected step.
      if (std::isfinite(trial_cost) && trial_cost <= cost - 1e-4 * gradient_.dot(u - u_trial_) &&
          trial_cost < cost) {
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
    step_size_ = 2.0 * alpha;
    const double decrease = (cost - trial_cost) / std::max(cost, 1e-300);
    u = u_trial_;
    cost = problem.evaluate(u, HorizonProblem::Derivatives::Full);
    problem.gradient(gradient_);
    ++diagnostics.accepted_iterations;
    if (decrease < settings_.tolerance) {
      ++iterations;
      break;
    }
  }
  diagnostics.final_cost = cost;
  return iterations;
}

PaperSolver::PaperSolver(const PredictiveSettings& settings) : settings_(settings) {
  u_trial_.setZero(2 * settings.horizon);
  gradient_.setZero(2 * settings.horizon);
}

int PaperSolver::solve(HorizonProblem& problem, Eigen::VectorXd& u,
                       PredictiveDiagnostics& diagnostics,
                       std::chrono::steady_clock::time_point step_start) noexcept {
  double cost = problem.evaluate(u, HorizonProblem::Derivatives::OneStep);
  diagnostics.initial_cost = cost;
  int iterations = 0;
  // Eqs. 53-58 as written: a fixed step along the one-step-Jacobian gradient, no line search.
  for (; iterations < settings_.max_iterations; ++iterations) {
    if (stop_on_budget(settings_.time_budget_us, step_start, diagnostics)) break;
    problem.paper_gradient(u, gradient_);
    u_trial_ = u - settings_.paper_learning_rate * gradient_;
    problem.project(u_trial_);
    // Eqs. 55-58 need only the one-step Jacobians B_n.
    const double trial_cost = problem.evaluate(u_trial_, HorizonProblem::Derivatives::OneStep);
    if (!std::isfinite(trial_cost) || !u_trial_.allFinite()) break;
    if (trial_cost > cost) diagnostics.monotone = false;
    u = u_trial_;
    cost = trial_cost;
    ++diagnostics.accepted_iterations;
  }
  diagnostics.final_cost = cost;
  return iterations;
}

}  // namespace anpc::control::detail
