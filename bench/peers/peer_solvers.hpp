#pragma once
// Other solvers on the predictive controller's problem of one sample (horizon_problem.hpp), and
// a controller that is ours in every part but the optimisation: the same set-up, feedforward,
// warm start (its own last solution shifted by one sample), speed limits and adaptation, with
// the corrections from one of these solvers instead of our Gauss-Newton. For the benchmarks and
// tests that compare them (docs/performance.md, "Other solvers on the same problem").

#include <Eigen/Core>
#include <chrono>
#include <memory>
#include <string_view>

#include "anpc/control/controller.hpp"
#include "anpc/control/nominal_predictor.hpp"
#include "anpc/control/predictive_controller.hpp"
#include "horizon_problem.hpp"

namespace anpc::peers {

enum class SolverKind {
  /// Ceres Solver, an AutoDiffCostFunction of the residuals, Levenberg-Marquardt with
  /// DENSE_NORMAL_CHOLESKY and the other options at their defaults.
  CeresDocumented,
  /// The same with the initial trust region radius 1e8 (default 1e4): a nearly undamped first
  /// step, as our Gauss-Newton's.
  CeresTuned,
  /// ceres::TinySolver on a TinySolverAutoDiffFunction of the residuals, radius 1e8; it has no
  /// bounds, so its result is projected onto them.
  TinySolver,
  /// Ipopt through its TNLP interface: the bounds as its bounds, the gradient J^T r and J^T J as
  /// the Hessian of the objective (no constraints), the warm start as the starting point.
  Ipopt,
};
[[nodiscard]] std::string_view to_string(SolverKind kind);

struct SolveResult {
  double cost = 0.0;  ///< 1/2 |r|^2 at the solution
  int iterations = 0;
  bool ok = false;               ///< the solver returned a finite solution without an error
  bool iteration_limit = false;  ///< it stopped on its iteration limit
};

/// When the Levenberg-Marquardt solvers stop: at their defaults (function tolerance 1e-6,
/// parameter 1e-8, gradient 1e-10, 50 iterations; the benchmarks'), or tight (1e-12 each, 500
/// iterations: at the minimum, for the tests that compare it with ours). Ipopt keeps its
/// defaults (tol 1e-8) in both.
enum class Stopping { Defaults, Tight };

/// One solver, set up for a problem's sizes (N in {5, 10}); solve() starts from u and leaves
/// the solution in it.
class Solver {
 public:
  virtual ~Solver() = default;
  virtual SolveResult solve(const HorizonProblem& problem, Eigen::VectorXd& u) = 0;
};
/// Throws std::invalid_argument for a horizon without an instantiation.
[[nodiscard]] std::unique_ptr<Solver> make_solver(SolverKind kind, const HorizonProblem& problem,
                                                  Stopping stopping = Stopping::Defaults);

/// PredictiveController with its optimisation done by `kind` (a HorizonSolver handed to it), on
/// the nominal predictor or the neural one (a PostureIdentifier of the default form; the
/// residuals are templated on both, HorizonProblem). The predictor's estimate and online
/// adaptation are ours, as the rest of the step.
class PeerController final : public control::Controller, private control::HorizonSolver {
 public:
  /// `predictor` and `feedforward` must outlive the controller. Throws std::invalid_argument for
  /// another predictor (HorizonProblem).
  PeerController(SolverKind kind, const control::ControlContext& context,
                 const control::PredictiveSettings& settings, control::Predictor& predictor,
                 control::Feedforward& feedforward, Stopping stopping = Stopping::Defaults);

  void reset(const Pose& initial_pose) override { inner_.reset(initial_pose); }
  Status step(const control::ControlInput& input,
              control::ControlOutput& output) noexcept override {
    return inner_.step(input, output);
  }
  [[nodiscard]] int horizon() const override { return inner_.horizon(); }
  [[nodiscard]] std::string_view name() const override { return to_string(kind_); }
  [[nodiscard]] const HorizonProblem& problem() const { return problem_; }

 private:
  /// Our set-up (estimate, feedforward, reference, bounds, the warm start from the last
  /// solution) is loaded into the peer's problem, their solve, our output.
  int solve(control::HorizonProblem& problem, Eigen::VectorXd& u,
            control::PredictiveDiagnostics& diagnostics,
            std::chrono::steady_clock::time_point step_start) noexcept override;

  SolverKind kind_;
  control::PredictiveController inner_;
  HorizonProblem problem_;
  std::unique_ptr<Solver> solver_;
};

}  // namespace anpc::peers
