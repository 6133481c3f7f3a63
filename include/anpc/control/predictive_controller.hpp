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

#include <Eigen/Core>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "anpc/control/context.hpp"
#include "anpc/control/controller.hpp"
#include "anpc/control/feedforward.hpp"
#include "anpc/control/motion_limits.hpp"
#include "anpc/control/predictor.hpp"
#include "anpc/estimation/state_estimator.hpp"
#include "anpc/plant/robot.hpp"

namespace anpc::control {

/// GaussNewtonReusedHessian is Gauss-Newton that keeps the first iteration's J^T J for the
/// step's later iterations and takes their exact gradient by the predictor's adjoint (a backward
/// pass) instead of a new residual Jacobian (forward sensitivities in 2N directions); the minimum
/// is the same. A new J^T J is formed when its step fails or converges slowly. It needs
/// Predictor::step_adjoint; without it, it is GaussNewton (docs/performance.md compares the two).
/// RealTimeIteration is one Gauss-Newton step per sample on the shifted warm start, linearised at
/// the state predicted for the sample before its measurement arrives (PredictiveController::
/// prepare, then feedback; docs/control.md): no line search, no iteration limit, no time budget.
/// The first sample after a reset, with no plan to continue, is solved to convergence.
enum class Optimizer { Paper, Gradient, GaussNewton, GaussNewtonReusedHessian, RealTimeIteration };
/// "paper", "gradient", "gauss-newton", "gauss-newton-reused-hessian", "rti".
[[nodiscard]] std::string_view to_string(Optimizer o);
/// The optimiser to_string names `name`, or none.
[[nodiscard]] std::optional<Optimizer> optimizer_from_string(std::string_view name);

/// Which element of the optimised sequence is applied: the first (receding horizon, default) or
/// the last, the literal reading of eqs. 75-76.
enum class ApplyRule { First, Last };
/// "first", "last".
[[nodiscard]] std::string_view to_string(ApplyRule a);
[[nodiscard]] std::optional<ApplyRule> apply_rule_from_string(std::string_view s);

/// The controller's tuning. The defaults are the tuned preset's (recipe::tuned_controller, `anpc
/// track`'s default, docs/control.md) at the paper's sample time, 0.5 s (tests/recipe/
/// options_test.cpp holds them to it). The paper's own controller is recipe::paper_controller.
struct PredictiveSettings {
  int horizon = 5;  ///< N
  /// Samples predicted past the horizon with zero correction (tau = tau_ref), whose pose errors
  /// also count: they judge the velocity the horizon leaves the robot with. Not in the paper
  /// (0 is the paper's cost); docs/control.md measures it.
  int tail_steps = 2;
  /// The predictor's step Delta [s], a whole multiple m of the sample time Ts (0: Ts).
  /// With m > 1 the horizon is N steps of Delta, the reference is read every m samples, and the
  /// plan is re-solved every sample: its first step's torques are applied over one sample, and
  /// the warm start is the last plan moved on by 1/m of a step (linear between its steps). The
  /// predictor must give the present state at every sample (ident::PostureIdentifier::
  /// set_control_phases, a predictor at Delta); the EKF then runs on the nominal robot at the
  /// sample time and the predictor observes its pose. The feedforward applied over a sample is
  /// the line through its first two steps' torques at the sample's middle (a held step's torque
  /// would come (Delta - Ts) / 2 late). Not with RealTimeIteration.
  double prediction_step_s = 0.0;
  /// The step the weights below are given for [s] (0: whatever the prediction step is). At a
  /// prediction step Delta the weights on errors, effort, speeds and limits count Delta /
  /// weight_step_s of theirs per step and the rate weight weight_step_s / Delta, so that the cost
  /// is the same time integral at every step (a rate is a difference over Delta).
  double weight_step_s = 0.5;
  double q = 100.0;      ///< weight on ex^2 + ey^2 [1/m^2]
  double q_theta = 1.0;  ///< weight on etheta^2 [1/rad^2]
  double r = 0.1;        ///< weight on |tau'|^2 [1/(N m)^2]
  double r_rate = 1.0;   ///< weight on |tau(n) - tau(n-1)|^2 [1/(N m)^2]
  /// Weight on the speed error (v_r - v)^2 of each predicted sample [s^2/m^2]. The speed and limit
  /// terms are the exact-gradient optimisers'; Optimizer::Paper (eqs. 55-58) leaves them out.
  double q_v = 100.0;
  double q_omega = 0.0;  ///< weight on (omega_r - omega)^2 of each sample [s^2/rad^2]
  /// w_limit on each predicted sample's speed beyond the context's speed limits [s^2/m^2] (which
  /// limit_motion() makes hard on the applied torques): the plan keeps to them
  /// too, not only the applied torque (0: only the applied torque; docs/control.md measures both).
  double motion_limit_weight = 1e4;
  /// The predictor's adaptation is held (Predictor::hold_adaptation) over a sample whose
  /// torques were at the torque limits or changed by the speed limits (with
  /// adapt_hold_at_limits), and over the start's transient, until the robot first comes within
  /// adapt_hold_error_m of the reference: what the model learns there is the limits' and the
  /// transient's, not the plant's.
  bool adapt_hold_at_limits = true;
  double adapt_hold_error_m = 0.05;
  Optimizer optimizer = Optimizer::GaussNewton;
  ApplyRule apply = ApplyRule::First;
  int max_iterations = 20;           ///< not read by RealTimeIteration (one step per sample)
  double tolerance = 1e-9;           ///< stop when an iteration lowers J by less than this fraction
  double paper_learning_rate = 1.0;  ///< eta of eqs. 55-58
  double time_budget_us = 0.0;       ///< stop iterating after this long (0: no budget)
  bool warm_start = true;            ///< start from the last solution shifted by one sample
  /// Throws std::invalid_argument naming the setting; `sample_time_s` is the loop's, of which
  /// prediction_step_s must be a whole multiple.
  void validate(double sample_time_s) const;
  /// m, the control samples per prediction step at sample time `sample_time_s` (1 when
  /// prediction_step_s is 0).
  [[nodiscard]] int stride(double sample_time_s) const {
    return prediction_step_s > 0 ? static_cast<int>(std::lround(prediction_step_s / sample_time_s))
                                 : 1;
  }
  /// Delta, the prediction step: the sample time at m = 1, else prediction_step_s.
  [[nodiscard]] double step_s(double sample_time_s) const {
    return stride(sample_time_s) == 1 ? sample_time_s : prediction_step_s;
  }
};

/// What the last step found, beyond ControlOutput.
struct PredictiveDiagnostics {
  double initial_cost = 0.0;
  double final_cost = 0.0;
  int accepted_iterations = 0;
  bool monotone = true;  ///< every accepted iteration lowered the cost
  bool stopped_on_budget = false;
};

class PredictiveController final : public Controller {
 public:
  /// `predictor` and `feedforward` must outlive the controller. Allocates its workspace once;
  /// throws std::invalid_argument on a bad context or settings. The state estimator is the
  /// context's (None: the predictor's series-parallel observe; Ekf: a Kalman filter on the
  /// predictor).
  PredictiveController(const ControlContext& context, PredictiveSettings settings,
                       Predictor& predictor, Feedforward& feedforward);

  void reset(const Pose& initial_pose) override;
  /// One sample: observe, feedforward, optimise, adapt. On an unusable input (InvalidInput) the
  /// predictor coasts on its model and the last plan's next sample is applied, for at most
  /// N + tail - 1 samples in a row; after that, and with ApplyRule::Last, zero torque.
  /// With Optimizer::RealTimeIteration it is prepare(input) (unless that was called with the same
  /// window) then feedback(input).
  Status step(const ControlInput& input, ControlOutput& output) noexcept override;
  /// The real-time iteration's preparation phase, for a robot loop to run between samples: for
  /// the sample that `next` describes (its time, reference window and the torques applied over the
  /// sample that ends there; its measurement is not read) it predicts the state one sample on from
  /// the present estimate under those torques, sets up the horizon there (feedforward, bounds, the
  /// warm start shifted by one sample), predicts it with the residual Jacobian and factors the
  /// damped J^T J. Returns InvalidInput (and prepares nothing) on an unusable window or estimate;
  /// with another optimiser it does nothing and returns Ok. Allocation-free, exception-free.
  Status prepare(const ControlInput& next) noexcept;
  /// The feedback phase: the measurement arrives, the estimator updates, the residuals are
  /// predicted from the estimate (no derivatives) and the Gauss-Newton step -(J^T J)^-1 J^T r
  /// from the prepared J and factor is taken, projected on the torque limits and applied. The
  /// input must carry the window, time and applied torques given to prepare(); if it does not,
  /// or prepare() was not called since the last sample, it prepares first (it is then step()).
  /// With another optimiser it is step(). Allocation-free, exception-free.
  Status feedback(const ControlInput& input, ControlOutput& output) noexcept;
  /// The reference window must reach t + (N + tail + 1) Delta (the feedforward looks one step
  /// further than the prediction): (N + tail + 1) m samples.
  [[nodiscard]] int horizon() const override { return (prediction_steps() + 1) * stride_; }
  /// m, the control samples per prediction step.
  [[nodiscard]] int stride() const { return stride_; }
  /// Delta, the prediction step [s].
  [[nodiscard]] double prediction_step_s() const { return step_s_; }
  /// Samples predicted: N + tail_steps.
  [[nodiscard]] int prediction_steps() const { return settings_.horizon + settings_.tail_steps; }
  [[nodiscard]] std::string_view name() const override { return "anpc"; }

  [[nodiscard]] const ControlContext& context() const { return context_; }
  [[nodiscard]] const PredictiveSettings& settings() const { return settings_; }
  [[nodiscard]] const PredictiveDiagnostics& diagnostics() const { return diagnostics_; }
  [[nodiscard]] const estimation::StateEstimator& estimator() const { return estimator_; }

 private:
  /// Reaches the steps below, so that tests can check each against its definition
  /// (tests/control/predictive_controller_access.hpp).
  friend struct PredictiveControllerTestAccess;

  /// Exact gradient of J1 with respect to u (valid after a prediction with Derivatives::Full).
  void horizon_gradient(Eigen::VectorXd& gradient) const;
  /// The same gradient by the predictor's adjoint, one backward pass over the prediction of u
  /// (with any derivatives). Returns false if the predictor has no adjoint.
  bool adjoint_gradient(const Eigen::VectorXd& u, Eigen::VectorXd& gradient);
  /// The paper's gradient (eqs. 55-58 with the one-step Jacobians of eqs. 69-74): each tau'(t+n)
  /// sees only the pose error at t+n+1, through dq(t+n+1)/dtau(t+n) (valid after a prediction
  /// with Derivatives::OneStep or Full).
  void paper_gradient(const Eigen::VectorXd& u, Eigen::VectorXd& gradient) const;
  /// What a prediction computes besides the residuals: nothing, the one-step torque Jacobians
  /// B_n (the paper's gradient), or also the residual Jacobian d residuals / d u.
  enum class Derivatives { None, OneStep, Full };
  /// Predicts the N + tail poses for corrections u (2N: tau'_R(t), tau'_L(t), tau'_R(t+1), ...)
  /// from the present state into states_ and residuals_, and returns J1.
  double predict(const Eigen::VectorXd& u, Derivatives derivatives);
  /// The first part of step() after the estimate: z0 (the present state `z0`), tau_ref, the
  /// reference, the bounds and the warm start.
  void set_up_horizon(const ControlInput& input, const Eigen::VectorXd& z0);
  /// The estimate from the input's measurement. False on an unusable input, with `output` then
  /// filled (hold_last_plan; the plan shifted first when `shift_plan`) and InvalidInput.
  bool estimate_present_state(const ControlInput& input, ControlOutput& output,
                              bool shift_plan) noexcept;
  /// The first part of step(): the estimate, then the horizon set up from it. `seen` is the
  /// input the feedforward sees (its pose the estimate's when there is a filter). False as
  /// estimate_present_state is.
  bool estimate_and_set_up(const ControlInput& input, ControlOutput& output,
                           ControlInput& seen) noexcept;
  /// The optimiser of the settings on the set-up horizon; returns its iterations.
  int solve(std::chrono::steady_clock::time_point start);
  /// The rest of a step after the optimisation that took `iterations`: the status, the output,
  /// the speed limits and the feedforward's adaptation (which sees `seen`).
  Status finish_step(const ControlInput& seen, int iterations, ControlOutput& output) noexcept;
  /// What a prepared real-time iteration was prepared for: the same window, time and torques.
  [[nodiscard]] bool prepared_for(const ControlInput& input) const noexcept;
  /// The real-time iteration's Gauss-Newton step from the prepared J and factor at the
  /// residuals predicted from the present estimate; returns the iterations taken (1, or 0 when
  /// the factor failed).
  int real_time_iteration();
  void project(Eigen::VectorXd& u) const;
  /// Moves the plan (u_ and, with `reference_too`, tau_ref_) on by one sample: one step at
  /// m = 1, 1/m of a step between its steps otherwise; the last step is held (u_: zero at m = 1).
  void shift_plan(bool reference_too) noexcept;
  bool over_budget(std::chrono::steady_clock::time_point start) const;
  /// Levenberg-Marquardt on the residuals: Optimizer::GaussNewton, and GaussNewtonReusedHessian
  /// when reuse_hessian_.
  int optimise_gauss_newton(std::chrono::steady_clock::time_point start);
  /// What the Gauss-Newton iterations carry from one to the next (in the source).
  struct GaussNewtonIterate;
  /// The steps of one Gauss-Newton iteration: a J^T J (at u_, or an earlier one kept), the damped
  /// step delta_ from it, the line search along delta_ (true when a trial lowered J1), and
  /// the accepted trial made u_ (true when the iterations stop).
  void gauss_newton_linearise(GaussNewtonIterate& it);
  void gauss_newton_solve(GaussNewtonIterate& it, int iteration);
  bool gauss_newton_line_search(GaussNewtonIterate& it);
  bool gauss_newton_accept(GaussNewtonIterate& it);
  /// J^T J + damping from the residual Jacobian of the last full prediction, factored, over the
  /// corrections not held at a bound (active_: at a bound with the gradient pushing beyond it).
  void factor_hessian();
  /// The full prediction at u_, its gradient and the factored J^T J (with its active set).
  void linearise();
  /// Zeroes the right-hand side of the factored system at the held corrections (no step there).
  void hold_active(Eigen::VectorXd& rhs) const noexcept;
  int optimise_gradient(std::chrono::steady_clock::time_point start);
  int optimise_paper(std::chrono::steady_clock::time_point start);
  /// On an unusable input: the last plan's next sample, or zero once the plan is used up. The
  /// plan is shifted by one sample first unless prepare() already did.
  void hold_last_plan(ControlOutput& output, bool shift = true) noexcept;
  /// The velocity (v, omega) at the present sample, from the estimate.
  [[nodiscard]] Eigen::Vector2d present_velocity() const;
  /// Passes output.tau through control::limit_motion (the hard speed limits).
  void limit_motion(ControlOutput& output) const noexcept;

  ControlContext context_;
  PredictiveSettings settings_;
  Predictor& predictor_;
  Feedforward& feedforward_;
  int stride_ = 1;       // m
  double step_s_ = 0.0;  // Delta
  /// The EKF's model at m > 1: the nominal robot at the sample time.
  std::unique_ptr<Predictor> sample_predictor_;
  estimation::StateEstimator estimator_;
  Eigen::VectorXd present_;  // at m > 1 with the EKF: the predictor's state after its pose
  /// The present state the horizon starts from: the estimator's, or present_.
  [[nodiscard]] const Eigen::VectorXd& present_state() const;
  std::vector<Pose> coarse_window_;  // the reference every m samples: N + tail + 2 poses
  /// `input` with the reference every m samples (coarse_window_, filled by set_up_horizon).
  [[nodiscard]] ControlInput coarse(const ControlInput& input) const noexcept;
  int nz_;                           // predictor state size
  int nu_;                           // 2N
  int nr_;                           // residual count
  int rows_per_sample_;              // pose (3), then the speed and limit rows that are on
  int extra_rows_;                   // rows_per_sample_ - 3
  std::array<bool, 2> speed_row_{};  // (v, omega): a row for the speed error
  std::array<bool, 2> limit_row_{};  // (v, omega): a row for the excess over the limits
  double sq_q_, sq_q_theta_, sq_r_, sq_r_rate_, sq_q_v_, sq_q_omega_, sq_limit_;
  double r_step_;  // r per prediction step

  // Workspace, allocated once.
  Eigen::VectorXd z0_;
  Eigen::MatrixXd states_;            // nz x (N + 1)
  std::vector<Eigen::MatrixXd> b_;    // nz x 2 per step of the horizon, dz_{n+1}/dtau_n
  Eigen::MatrixXd sensitivity_;       // nz x 2N, d z_n / d u
  Eigen::MatrixXd sensitivity_next_;  // nz x 2N
  Eigen::VectorXd z_next_;
  Eigen::VectorXd adjoint_, adjoint_next_;  // nz, dJ/dz_n in the backward pass
  std::vector<Torques> tau_ref_;            // N
  std::vector<Pose> reference_;             // N + 1
  Torques last_applied_ = Torques::Zero();
  Pose present_pose_ = Pose::Zero(), previous_pose_ = Pose::Zero();  // estimated, at k and k - 1
  bool pose_gap_ = false;      // a sample was unusable since present_pose_
  double theta_branch_ = 0.0;  // 2 pi k subtracted from theta_r - theta
  Eigen::VectorXd u_, u_trial_, gradient_, delta_;
  Eigen::VectorXd lower_, upper_;
  std::vector<char> active_;   // nu: held at its bound in the Gauss-Newton step
  bool any_held_ = false;      // some entry of active_ is set
  Eigen::VectorXd residuals_;  // nr
  /// The speed and limit rows of each sample as functions of its two poses: their derivatives
  /// with respect to the later pose (first 3 columns) and the earlier one (last 3).
  std::vector<Eigen::Matrix<double, 4, 6>> extra_d_pose_;
  std::vector<Eigen::Vector2d> reference_speed_;  // (v_r, omega_r) of each predicted sample
  /// Fills the speed and limit residuals of sample i (poses i and i + 1) and their pose
  /// derivatives.
  void speed_rows(int i, const Pose& from, const Pose& to);
  Eigen::MatrixXd jacobian_;  // nr x 2N
  Eigen::MatrixXd hessian_;   // 2N x 2N: damped J^T J, then its Cholesky factor (lower)
  bool hessian_factored_ = false;
  Eigen::MatrixXd hessian_constant_;  // 2N x 2N, J^T J of the effort and rate rows
  double step_size_ = 1.0;            // remembered gradient step
  double damping_ = 1e-6;             // Levenberg-Marquardt
  bool reuse_hessian_ = false;        // GaussNewtonReusedHessian and the predictor has an adjoint
  bool have_previous_ = false;
  int missed_samples_ = 0;          // consecutive unusable inputs
  bool hold_adaptation_ = true;     // over the sample the last step's torques drive (reset: true)
  bool reached_reference_ = false;  // within adapt_hold_error_m of it once since reset
  // The real-time iteration: prepared for this window (N + tail + 2 poses), time and torques.
  bool prepared_ = false;
  std::vector<Pose> prepared_window_;
  double prepared_t_s_ = 0.0;
  Eigen::VectorXd plan_;  // 2N: the corrections of the last feedback, which prepare() shifts
  PredictiveDiagnostics diagnostics_;
};

}  // namespace anpc::control
