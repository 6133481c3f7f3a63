#pragma once
// The predictive controller's own optimisers of the horizon problem (make_horizon_solver):
// Gauss-Newton / Levenberg-Marquardt with the active set of the torque bounds (also with a
// reused J^T J, and the real-time iteration's single step), gradient descent with the exact
// gradient, and the paper's gradient descent. Internal to the library.

#include <Eigen/Core>
#include <chrono>
#include <vector>

#include "anpc/control/horizon_problem.hpp"

namespace anpc::control::detail {

/// Whether a step that began at `start` has spent `budget_us` (0: no budget); when it has, the
/// step's diagnostics say it stopped on its budget.
[[nodiscard]] bool stop_on_budget(double budget_us, std::chrono::steady_clock::time_point start,
                                  PredictiveDiagnostics& diagnostics);

/// Levenberg-Marquardt on the residuals: Optimizer::GaussNewton, and GaussNewtonReusedHessian
/// when `reuse_hessian`; its linearisation and single step are the real-time iteration's.
class GaussNewtonSolver final : public HorizonSolver {
 public:
  GaussNewtonSolver(const PredictiveSettings& settings, bool reuse_hessian);
  int solve(HorizonProblem& problem, Eigen::VectorXd& u, PredictiveDiagnostics& diagnostics,
            std::chrono::steady_clock::time_point step_start) noexcept override;
  /// Sizes the real-time step's workspace for `problem`'s residuals (once, before the first
  /// real_time_step, so that the step allocates nothing).
  void size_for(const HorizonProblem& problem) {
    model_residuals_.setZero(problem.residual_count());
  }
  /// The full evaluation at u, its gradient and the factored J^T J (with its active set).
  void linearise(HorizonProblem& problem, const Eigen::VectorXd& u) noexcept;
  /// The real-time iteration's Gauss-Newton step from the factor of the last linearise() at the
  /// residuals of `problem` at u (without derivatives: the Jacobian is the linearisation's);
  /// returns the iterations taken (1, or 0 when the factor failed). The cost reported is the
  /// Gauss-Newton model's at the step, 1/2 |r + J delta|^2.
  int real_time_step(HorizonProblem& problem, Eigen::VectorXd& u,
                     PredictiveDiagnostics& diagnostics) noexcept;

 private:
  struct Iterate;
  /// The steps of one iteration: a J^T J (at u, or an earlier one kept), the damped step delta_
  /// from it, the line search along delta_ (true when a trial lowered J1), and the accepted
  /// trial made u (true when the iterations stop).
  void linearise_at(Iterate& it);
  void solve_step(Iterate& it, int iteration);
  bool line_search(Iterate& it);
  bool accept(Iterate& it);
  /// J^T J + damping from the residual Jacobian of the last full evaluation, factored, over the
  /// corrections not held at a bound (active_: at a bound with the gradient pushing beyond it).
  void factor_hessian(const HorizonProblem& problem, const Eigen::VectorXd& u) noexcept;
  /// Zeroes the right-hand side of the factored system at the held corrections (no step there).
  void hold_active(Eigen::VectorXd& rhs) const noexcept;

  PredictiveSettings settings_;  // its stopping: max_iterations, tolerance, time_budget_us
  bool reuse_hessian_;
  double damping_ = 1e-6;
  Eigen::VectorXd u_trial_, gradient_, delta_, model_residuals_;
  Eigen::MatrixXd hessian_;  // 2N x 2N: damped J^T J, then its Cholesky factor (lower)
  bool hessian_factored_ = false;
  std::vector<char> active_;  // 2N: held at its bound in the step
  bool any_held_ = false;     // some entry of active_ is set
};

/// Gradient descent with the exact horizon gradient and a backtracking (Armijo) step.
class GradientSolver final : public HorizonSolver {
 public:
  explicit GradientSolver(const PredictiveSettings& settings);
  int solve(HorizonProblem& problem, Eigen::VectorXd& u, PredictiveDiagnostics& diagnostics,
            std::chrono::steady_clock::time_point step_start) noexcept override;

 private:
  PredictiveSettings settings_;  // its stopping: max_iterations, tolerance, time_budget_us
  double step_size_ = 1.0;       // remembered between iterations
  Eigen::VectorXd u_trial_, gradient_;
};

/// The paper's gradient descent (eqs. 53-58): a fixed step along the one-step-Jacobian gradient.
class PaperSolver final : public HorizonSolver {
 public:
  explicit PaperSolver(const PredictiveSettings& settings);
  int solve(HorizonProblem& problem, Eigen::VectorXd& u, PredictiveDiagnostics& diagnostics,
            std::chrono::steady_clock::time_point step_start) noexcept override;

 private:
  PredictiveSettings settings_;  // max_iterations, paper_learning_rate, time_budget_us
  Eigen::VectorXd u_trial_, gradient_;
};

}  // namespace anpc::control::detail
