// The real-time iteration (real_time_iteration.hpp): the preparation phase and the feedback phase.
#include "anpc/control/real_time_iteration.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "horizon_solvers.hpp"
#include "predictive_core.hpp"
#include "predictive_internal.hpp"

namespace anpc::control {

namespace {

// (validate() refuses a prediction step other than the sample time with it.)
const PredictiveSettings& real_time(const PredictiveSettings& settings) {
  predictive_detail::require(settings.optimizer == Optimizer::RealTimeIteration,
                             "RealTimeIteration runs the optimiser \"rti\" only");
  return settings;
}

}  // namespace

RealTimeIteration::RealTimeIteration(const ControlContext& context, PredictiveSettings settings,
                                     Predictor& predictor, Feedforward& feedforward)
    : core_(std::make_unique<detail::PredictiveCore>(context, real_time(settings), predictor,
                                                     feedforward)),
      solver_(std::make_unique<detail::GaussNewtonSolver>(settings, false)) {
  solver_->size_for(core_->problem_);
  predicted_.setZero(core_->problem_.state_size());
  plan_.setZero(core_->problem_.corrections());
  prepared_window_.assign(static_cast<std::size_t>(core_->prediction_steps()) + 2, Pose::Zero());
}

RealTimeIteration::~RealTimeIteration() = default;

void RealTimeIteration::reset(const Pose& initial_pose) {
  core_->reset(initial_pose);
  prepared_ = false;
  plan_.setZero();
}

Status RealTimeIteration::step(const ControlInput& input, ControlOutput& output) noexcept {
  return feedback(input, output);
}

Status RealTimeIteration::prepare(const ControlInput& next) noexcept {
  detail::PredictiveCore& c = *core_;
  prepared_ = false;
  const Eigen::VectorXd& present = c.estimator_.state();
  if (!predictive_detail::window_usable(next, c.horizon()) || !next.last_applied.allFinite() ||
      !std::isfinite(next.t_s) || !present.allFinite()) {
    return Status::InvalidInput;
  }
  if (c.have_previous_) {
    // The state the measurement will be compared with: the present estimate one sample on under
    // the torques applied over it. The feedforward sees its pose as the measured one.
    c.predictor_.step(present, next.last_applied, predicted_, nullptr, nullptr);
    ControlInput predicted = next;
    predicted.measured_pose = predicted_.head<3>();
    c.u_ = plan_;  // a second prepare() for another window shifts the same plan
    c.set_up_horizon(predicted, predicted_);
    solver_->linearise(c.problem_, c.u_);
  } else {
    c.last_applied_ = next.last_applied;  // the first sample is solved in feedback (see there)
  }
  std::copy_n(next.reference.begin(), prepared_window_.size(), prepared_window_.begin());
  prepared_t_s_ = next.t_s;
  prepared_applied_ = next.last_applied;
  prepared_ = true;
  return Status::Ok;
}

bool RealTimeIteration::prepared_for(const ControlInput& input) const noexcept {
  return prepared_ && input.t_s == prepared_t_s_ && input.last_applied == prepared_applied_ &&
         input.reference.size() >= prepared_window_.size() &&
         std::equal(prepared_window_.begin(), prepared_window_.end(), input.reference.begin());
}

Status RealTimeIteration::feedback(const ControlInput& input, ControlOutput& output) noexcept {
  detail::PredictiveCore& c = *core_;
  if (!prepared_for(input)) (void)prepare(input);
  const bool prepared = prepared_;
  prepared_ = false;
  c.diagnostics_ = {};
  output = ControlOutput{};
  if (!c.estimate_present_state(input, output, !prepared)) {
    plan_ = c.u_;
    return output.status;
  }
  const ControlInput seen = c.seen(input);
  if (!prepared && c.have_previous_) {
    // No prepared linearisation (the estimate before this measurement was unusable): linearise
    // at the estimate itself.
    c.set_up_horizon(seen, c.estimator_.state());
    solver_->linearise(c.problem_, c.u_);
  }
  c.problem_.set_present(c.estimator_.state());
  c.present_pose_ = c.estimator_.state().head<3>();
  int iterations = 1;
  if (!c.have_previous_) {
    // The first sample after a reset has no plan to continue: it is solved to convergence, as
    // GaussNewton would (one step from zero corrections loses the robot in the lemniscate's
    // start, docs/control.md).
    c.set_up_horizon(seen, c.estimator_.state());
    iterations = solver_->solve(c.problem_, c.u_, c.diagnostics_, std::chrono::steady_clock::now());
  } else {
    iterations = solver_->real_time_step(c.problem_, c.u_, c.diagnostics_);
  }
  c.have_previous_ = true;
  const Status status = c.finish_step(seen, iterations, output);
  plan_ = c.u_;
  return status;
}

int RealTimeIteration::horizon() const { return core_->horizon(); }
int RealTimeIteration::prediction_steps() const { return core_->prediction_steps(); }
const ControlContext& RealTimeIteration::context() const { return core_->context_; }
const PredictiveSettings& RealTimeIteration::settings() const { return core_->settings_; }
const PredictiveDiagnostics& RealTimeIteration::diagnostics() const { return core_->diagnostics_; }
const estimation::StateEstimator& RealTimeIteration::estimator() const { return core_->estimator_; }
const HorizonProblem& RealTimeIteration::problem() const { return core_->problem_; }
const Eigen::VectorXd& RealTimeIteration::corrections() const { return core_->u_; }

}  // namespace anpc::control
