#pragma once
// The predictive controller as a real-time iteration (docs/control.md): the cost, the horizon
// problem, the estimate and the plan of PredictiveController, but one Gauss-Newton step per sample
// on the shifted warm start, linearised at the state predicted for the sample before its
// measurement arrives. prepare() does everything that does not need the measurement; feedback()
// then costs a prediction without derivatives, J^T r and two triangular solves. No line search,
// no iteration limit, no time budget, except on the first sample after a reset: with no plan to
// continue, it is solved to convergence, as Optimizer::GaussNewton would (max_iterations,
// tolerance and time_budget_us apply to it alone).

#include <Eigen/Core>
#include <memory>
#include <string_view>

#include "anpc/control/context.hpp"
#include "anpc/control/controller.hpp"
#include "anpc/control/feedforward.hpp"
#include "anpc/control/horizon_problem.hpp"
#include "anpc/control/predictive_settings.hpp"
#include "anpc/control/predictor.hpp"
#include "anpc/estimation/state_estimator.hpp"

namespace anpc::control {

namespace detail {
struct PredictiveCore;
class GaussNewtonSolver;
}  // namespace detail

class RealTimeIteration final : public Controller {
 public:
  /// `predictor` and `feedforward` must outlive the controller. `settings.optimizer` must be
  /// Optimizer::RealTimeIteration, and the prediction step the sample time. Allocates its
  /// workspace once; throws std::invalid_argument on a bad context or settings.
  RealTimeIteration(const ControlContext& context, PredictiveSettings settings,
                    Predictor& predictor, Feedforward& feedforward);
  ~RealTimeIteration() override;
  RealTimeIteration(const RealTimeIteration&) = delete;
  RealTimeIteration& operator=(const RealTimeIteration&) = delete;

  void reset(const Pose& initial_pose) override;
  /// prepare(input) (unless that was called with the same window) then feedback(input).
  Status step(const ControlInput& input, ControlOutput& output) noexcept override;
  /// The preparation phase, for a robot loop to run between samples: for the sample that `next`
  /// describes (its time, reference window and the torques applied over the sample that ends
  /// there; its measurement is not read) it predicts the state one sample on from the present
  /// estimate under those torques, sets up the horizon there (feedforward, bounds, the warm start
  /// shifted by one sample), predicts it with the residual Jacobian and factors the damped
  /// J^T J. Returns InvalidInput (and prepares nothing) on an unusable window or estimate.
  /// Allocation-free, exception-free.
  Status prepare(const ControlInput& next) noexcept;
  /// The feedback phase: the measurement arrives, the estimator updates, the residuals are
  /// predicted from the estimate (no derivatives) and the Gauss-Newton step -(J^T J)^-1 J^T r
  /// from the prepared J and factor is taken, projected on the torque limits and applied. The
  /// input must carry the window, time and applied torques given to prepare(); if it does not,
  /// or prepare() was not called since the last sample, it prepares first (it is then step()).
  /// On an unusable input, as PredictiveController::step. Allocation-free, exception-free.
  Status feedback(const ControlInput& input, ControlOutput& output) noexcept;
  /// As PredictiveController::horizon: N + tail + 1 samples.
  [[nodiscard]] int horizon() const override;
  [[nodiscard]] int prediction_steps() const;
  [[nodiscard]] std::string_view name() const override { return "anpc"; }

  [[nodiscard]] const ControlContext& context() const;
  [[nodiscard]] const PredictiveSettings& settings() const;
  [[nodiscard]] const PredictiveDiagnostics& diagnostics() const;
  [[nodiscard]] const estimation::StateEstimator& estimator() const;
  /// The horizon problem as the last prepare() or feedback() left it.
  [[nodiscard]] const HorizonProblem& problem() const;
  /// The plan: the corrections u (2N) of the last feedback, which the next prepare() shifts.
  [[nodiscard]] const Eigen::VectorXd& corrections() const;

 private:
  /// What a prepared iteration was prepared for: the same window, time and torques.
  [[nodiscard]] bool prepared_for(const ControlInput& input) const noexcept;

  std::unique_ptr<detail::PredictiveCore> core_;
  std::unique_ptr<detail::GaussNewtonSolver> solver_;
  Eigen::VectorXd predicted_;  // the state prepare() predicts for the next sample
  Eigen::VectorXd plan_;       // 2N: the corrections of the last feedback, which prepare() shifts
  bool prepared_ = false;
  std::vector<Pose> prepared_window_;  // N + tail + 2 poses
  double prepared_t_s_ = 0.0;
  Torques prepared_applied_ = Torques::Zero();
};

}  // namespace anpc::control
