// make_horizon_solver, and the time budget the optimisers share (horizon_solvers.hpp; the
// optimisers are gauss_newton_solver.cpp and descent_solvers.cpp).
#include "horizon_solvers.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "predictive_internal.hpp"

namespace anpc::control {

namespace detail {

bool stop_on_budget(double budget_us, std::chrono::steady_clock::time_point start,
                    PredictiveDiagnostics& diagnostics) {
  if (budget_us <= 0.0) return false;
  const auto elapsed = std::chrono::steady_clock::now() - start;
  if (std::chrono::duration<double, std::micro>(elapsed).count() < budget_us) return false;
  diagnostics.stopped_on_budget = true;
  return true;
}

}  // namespace detail

std::unique_ptr<HorizonSolver> make_horizon_solver(const PredictiveSettings& settings,
                                                   const Predictor& predictor) {
  predictive_detail::require(settings.horizon >= 1, "horizon must be >= 1");
  switch (settings.optimizer) {
    case Optimizer::GaussNewton:
      return std::make_unique<detail::GaussNewtonSolver>(settings, false);
    case Optimizer::GaussNewtonReusedHessian: {
      // Whether the predictor has an adjoint (the reused J^T J needs one): asked once, at z = 0.
      const Eigen::VectorXd zero = Eigen::VectorXd::Zero(predictor.state_size());
      Eigen::VectorXd w_state = zero;
      Torques unused;
      const bool adjoint = predictor.step_adjoint(zero, Torques::Zero(), zero, w_state, unused);
      return std::make_unique<detail::GaussNewtonSolver>(settings, adjoint);
    }
    case Optimizer::Gradient:
      return std::make_unique<detail::GradientSolver>(settings);
    case Optimizer::Paper:
      return std::make_unique<detail::PaperSolver>(settings);
    case Optimizer::RealTimeIteration:
      break;
  }
  predictive_detail::require(
      false,
      "the real-time iteration is the controller control::RealTimeIteration, "
      "not an optimiser of PredictiveController");
  return nullptr;
}

}  // namespace anpc::control
