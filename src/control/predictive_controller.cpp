// The predictive controller: one step as estimate, set up, solve, finish (predictive_core.cpp
// holds the shared parts, horizon_problem.cpp the problem, horizon_solvers.cpp its optimisers).
#include "anpc/control/predictive_controller.hpp"

#include <chrono>

#include "predictive_core.hpp"
#include "predictive_internal.hpp"

namespace anpc::control {

namespace {

const PredictiveSettings& not_real_time(const PredictiveSettings& settings) {
  predictive_detail::require(settings.optimizer != Optimizer::RealTimeIteration,
                             "the real-time iteration is the controller "
                             "control::RealTimeIteration (real_time_iteration.hpp)");
  return settings;
}

}  // namespace

PredictiveController::PredictiveController(const ControlContext& context,
                                           PredictiveSettings settings, Predictor& predictor,
                                           Feedforward& feedforward)
    : core_(std::make_unique<detail::PredictiveCore>(context, not_real_time(settings), predictor,
                                                     feedforward)),
      own_solver_(make_horizon_solver(settings, predictor)),
      solver_(own_solver_.get()) {}

PredictiveController::PredictiveController(const ControlContext& context,
                                           PredictiveSettings settings, Predictor& predictor,
                                           Feedforward& feedforward, HorizonSolver& solver)
    : core_(std::make_unique<detail::PredictiveCore>(context, not_real_time(settings), predictor,
                                                     feedforward)),
      solver_(&solver) {}

PredictiveController::~PredictiveController() = default;

void PredictiveController::reset(const Pose& initial_pose) { core_->reset(initial_pose); }

Status PredictiveController::step(const ControlInput& input, ControlOutput& output) noexcept {
  const auto start = std::chrono::steady_clock::now();
  detail::PredictiveCore& c = *core_;
  c.diagnostics_ = {};
  output = ControlOutput{};
  ControlInput seen;
  if (!c.estimate_and_set_up(input, output, seen)) return output.status;
  const int iterations = solver_->solve(c.problem_, c.u_, c.diagnostics_, start);
  c.have_previous_ = true;
  return c.finish_step(seen, iterations, output);
}

int PredictiveController::horizon() const { return core_->horizon(); }
int PredictiveController::stride() const { return core_->stride_; }
double PredictiveController::prediction_step_s() const { return core_->step_s_; }
int PredictiveController::prediction_steps() const { return core_->prediction_steps(); }
const ControlContext& PredictiveController::context() const { return core_->context_; }
const PredictiveSettings& PredictiveController::settings() const { return core_->settings_; }
const PredictiveDiagnostics& PredictiveController::diagnostics() const {
  return core_->diagnostics_;
}
const estimation::StateEstimator& PredictiveController::estimator() const {
  return core_->estimator_;
}
HorizonProblem& PredictiveController::problem() { return core_->problem_; }
const HorizonProblem& PredictiveController::problem() const { return core_->problem_; }
const Eigen::VectorXd& PredictiveController::corrections() const { return core_->u_; }

}  // namespace anpc::control
