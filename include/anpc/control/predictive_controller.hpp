#pragma once
// The feedback predictive controller of section III.C (eqs. 34-76) around a feedforward:
// tau = tau_ref + tau' (eqs. 37-38), with tau' the minimiser over N predicted samples of
//
//   J1 = 1/2 sum_{n=1..N} [ q (ex^2 + ey^2) + q_theta etheta^2 ](t+n)
//      + 1/2 r sum_{n=0..N-1} |tau'(t+n)|^2 + 1/2 r_rate sum_{n=0..N-1} |tau(t+n) - tau(t+n-1)|^2
//      + 1/2 sum_{n=0..N+T-1} [ q_v (v_r - v)^2 + q_omega (omega_r - omega)^2 ](t+n)
//      + 1/2 w_limit sum_{n=0..N+T-1} [ d(v, [-v_rev, v_max])^2 + d(omega, +/-omega_max)^2 ](t+n)
//
// (eq. 52; the rate, speed and limit terms are not in the paper; the limits are also kept by
// limit_motion() on the applied torque),
// predicted through any control::Predictor (T = tail_steps). The speeds are those of each predicted
// sample, from its two poses: v = ((x(n+1) - x(n)) cos(theta_m) + (y(n+1) - y(n)) sin(theta_m)) /
// Ts with theta_m the mean heading, omega = (theta(n+1) - theta(n)) / Ts; the reference's the same
// way; d(., [a, b]) is the distance outside the interval (MotionLimits). Three optimisers: the
// paper's gradient descent with the one-step Jacobians of eqs. 69-74, gradient descent with the
// exact horizon gradient and a backtracking step, and Gauss-Newton / Levenberg-Marquardt on the
// exact Jacobian of the residuals (also in a variant that keeps its first J^T J, and as a real-time
// iteration: one Gauss-Newton step per sample, linearised before the measurement arrives). Torque
// limits are box constraints handled inside the optimiser by projection; Gauss-Newton also holds
// the corrections at a bound the gradient pushes beyond out of its step (the active set), so that
// its step is the Newton step over the free ones (docs/control.md, "Torque limits").
//
// The horizon problem is control::HorizonProblem (horizon_problem.hpp), its optimisers
// HorizonSolvers; the real-time iteration is a controller of its own (real_time_iteration.hpp).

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
}

class PredictiveController final : public Controller {
 public:
  /// `predictor` and `feedforward` must outlive the controller. Allocates its workspace once;
  /// throws std::invalid_argument on a bad context or settings (also for
  /// Optimizer::RealTimeIteration: that is RealTimeIteration). The state estimator is the
  /// context's (None: the predictor's series-parallel observe; Ekf: a Kalman filter on the
  /// predictor).
  PredictiveController(const ControlContext& context, PredictiveSettings settings,
                       Predictor& predictor, Feedforward& feedforward);
  /// The same controller optimising with `solver` (which must outlive it) instead of the
  /// optimiser settings.optimizer names.
  PredictiveController(const ControlContext& context, PredictiveSettings settings,
                       Predictor& predictor, Feedforward& feedforward, HorizonSolver& solver);
  ~PredictiveController() override;
  PredictiveController(const PredictiveController&) = delete;
  PredictiveController& operator=(const PredictiveController&) = delete;

  void reset(const Pose& initial_pose) override;
  /// One sample: estimate, set up the horizon, solve, finish (the output, the speed limits, the
  /// adaptation). On an unusable input (InvalidInput) the predictor coasts on its model and the
  /// last plan's next sample is applied, for at most N + tail - 1 samples in a row; after that,
  /// and with ApplyRule::Last, zero torque.
  Status step(const ControlInput& input, ControlOutput& output) noexcept override;
  /// The reference window must reach t + (N + tail + 1) Delta (the feedforward looks one step
  /// further than the prediction): (N + tail + 1) m samples.
  [[nodiscard]] int horizon() const override;
  /// m, the control samples per prediction step.
  [[nodiscard]] int stride() const;
  /// Delta, the prediction step [s].
  [[nodiscard]] double prediction_step_s() const;
  /// Samples predicted: N + tail_steps.
  [[nodiscard]] int prediction_steps() const;
  [[nodiscard]] std::string_view name() const override { return "anpc"; }

  [[nodiscard]] const ControlContext& context() const;
  [[nodiscard]] const PredictiveSettings& settings() const;
  [[nodiscard]] const PredictiveDiagnostics& diagnostics() const;
  [[nodiscard]] const estimation::StateEstimator& estimator() const;
  /// The horizon problem as the last valid step set it up, its last evaluation the optimiser's.
  /// Evaluating it between steps changes nothing the next step reads: each step sets it up anew.
  [[nodiscard]] HorizonProblem& problem();
  [[nodiscard]] const HorizonProblem& problem() const;
  /// The plan: the corrections u (2N) the last step applied the first (or last) of, from which
  /// the next step's warm start is moved on.
  [[nodiscard]] const Eigen::VectorXd& corrections() const;

 private:
  std::unique_ptr<detail::PredictiveCore> core_;
  std::unique_ptr<HorizonSolver> own_solver_;
  HorizonSolver* solver_;
};

}  // namespace anpc::control
