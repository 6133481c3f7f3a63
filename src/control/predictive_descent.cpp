// The predictive controller's descent optimisers: the exact gradient with a backtracking step, and
// the paper's gradient descent of eqs. 55-58.
#include <algorithm>
#include <cmath>
#include <limits>

#include "anpc/control/predictive_controller.hpp"
#include "predictive_internal.hpp"

namespace anpc::control {

int PredictiveController::optimise_gradient(std::chrono::steady_clock::time_point start) {
  double cost = predict(u_, Derivatives::Full);
  diagnostics_.initial_cost = cost;
  horizon_gradient(gradient_);
  // A first step from the curvature scale |J|_F^2 / (2N), then backtracking and growth.
  const double curvature = jacobian_.squaredNorm() / nu_;
  step_size_ = curvature > 0 ? 1.0 / curvature : 1.0;
  int iterations = 0;
  for (; iterations < settings_.max_iterations; ++iterations) {
    if (over_budget(start)) {
      diagnostics_.stopped_on_budget = true;
      break;
    }
    bool accepted = false;
    double trial_cost = cost;
    double alpha = step_size_;
    for (int search = 0; search < 20; ++search, alpha *= 0.5) {
      u_trial_ = u_ - alpha * gradient_;
      project(u_trial_);
      trial_cost = predict(u_trial_, Derivatives::None);
      // Armijo on the projected step.
      if (std::isfinite(trial_cost) && trial_cost <= cost - 1e-4 * gradient_.dot(u_ - u_trial_) &&
          trial_cost < cost) {
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
    step_size_ = 2.0 * alpha;
    const double decrease = (cost - trial_cost) / std::max(cost, 1e-300);
    u_ = u_trial_;
    cost = predict(u_, Derivatives::Full);
    horizon_gradient(gradient_);
    ++diagnostics_.accepted_iterations;
    if (decrease < settings_.tolerance) {
      ++iterations;
      break;
    }
  }
  diagnostics_.final_cost = cost;
  return iterations;
}

int PredictiveController::optimise_paper(std::chrono::steady_clock::time_point start) {
  double cost = predict(u_, Derivatives::OneStep);
  diagnostics_.initial_cost = cost;
  int iterations = 0;
  // Eqs. 53-58 as written: a fixed step along the one-step-Jacobian gradient, no line search.
  for (; iterations < settings_.max_iterations; ++iterations) {
    if (over_budget(start)) {
      diagnostics_.stopped_on_budget = true;
      break;
    }
    paper_gradient(u_, gradient_);
    u_trial_ = u_ - settings_.paper_learning_rate * gradient_;
    project(u_trial_);
    // Eqs. 55-58 need only the one-step Jacobians B_n.
    const double trial_cost = predict(u_trial_, Derivatives::OneStep);
    if (!std::isfinite(trial_cost) || !u_trial_.allFinite()) break;
    if (trial_cost > cost) diagnostics_.monotone = false;
    u_ = u_trial_;
    cost = trial_cost;
    ++diagnostics_.accepted_iterations;
  }
  diagnostics_.final_cost = cost;
  return iterations;
}

}  // namespace anpc::control
