#pragma once
// The predictive controller's horizon problem at one sample: J1 of the corrections u over N
// predicted samples and the tail (predictive_controller.hpp gives the cost), as a nonlinear least
// squares problem J1 = 1/2 |r(u)|^2 with box bounds on u. The rows of r: for each of the N + tail
// predicted samples its weighted pose errors, then its speed and limit rows that are on
// (rows_per_sample() in all); then the 2N effort rows sqrt(r) u and the 2N rate rows. The
// corrections u are (tau'_R(t), tau'_L(t), tau'_R(t+1), ...), 2N of them.
//
// set_up() fixes what a sample gives (the present state, the reference, the feedforward torques,
// the bounds); evaluate() predicts the horizon for a u, with the derivatives asked for; the
// gradients and the residual Jacobian are those of the last evaluation. Everything is allocated
// by the constructor; set_up() and evaluate() are allocation-free and exception-free. The
// controllers (PredictiveController, RealTimeIteration) set it up every sample and hand it to
// their optimiser, a HorizonSolver.

#include <Eigen/Core>
#include <array>
#include <chrono>
#include <memory>
#include <vector>

#include "anpc/control/context.hpp"
#include "anpc/control/controller.hpp"
#include "anpc/control/feedforward.hpp"
#include "anpc/control/predictive_settings.hpp"
#include "anpc/control/predictor.hpp"

namespace anpc::control {

class HorizonProblem {
 public:
  /// What an evaluation computes besides the residuals: nothing, the one-step torque Jacobians
  /// B_n = dz(n+1)/dtau(n) (the paper's gradient), or also the residual Jacobian dr/du.
  enum class Derivatives { None, OneStep, Full };

  /// The problem of `settings` in `context`, predicted through `predictor` (which must outlive
  /// it) at the prediction step settings.step_s(context.sample_time_s). Throws
  /// std::invalid_argument on bad settings or a predictor whose state does not start with the
  /// pose.
  HorizonProblem(const ControlContext& context, const PredictiveSettings& settings,
                 Predictor& predictor);
  ~HorizonProblem();
  HorizonProblem(HorizonProblem&&) noexcept;
  HorizonProblem& operator=(HorizonProblem&&) = delete;
  HorizonProblem(const HorizonProblem&) = delete;
  HorizonProblem& operator=(const HorizonProblem&) = delete;

  /// The problem at one sample: `input`'s reference every prediction step (reference[i] at
  /// t + i Delta, N + tail + 2 poses: the feedforward looks one step further) and its torques
  /// applied over the last sample; `present` the predictor's state there. The feedforward's
  /// torques over the N + tail steps come from `feedforward` (which sees `input`), the bounds on
  /// u keep tau_ref + u within the context's torque limits, and the orientation errors are
  /// measured on the branch that puts the present one in (-pi, pi].
  void set_up(const ControlInput& input, const Eigen::VectorXd& present,
              Feedforward& feedforward) noexcept;
  /// Moves the present state to `present`, all else of the set-up kept (the real-time
  /// iteration's feedback phase: the problem was set up at a predicted state).
  void set_present(const Eigen::VectorXd& present) noexcept;
  /// Moves the feedforward torques on by one control sample, 1/`stride` of a step (linear
  /// between the steps; the last is held): the plan of a sample whose input is unusable.
  void shift_reference_torques(int stride) noexcept;

  /// J1 at corrections `u` (2N), with the residuals, the predicted states and the derivatives
  /// asked for kept for the accessors below. Past the horizon (the tail) the corrections are
  /// zero.
  double evaluate(const Eigen::VectorXd& u, Derivatives derivatives) noexcept;
  /// dJ1/du = J^T r after an evaluation with Derivatives::Full.
  void gradient(Eigen::VectorXd& gradient) const noexcept;
  /// The same gradient by the predictor's adjoint, one backward pass over the last evaluation
  /// (at `u`, with any derivatives). False if the predictor has no adjoint.
  bool adjoint_gradient(const Eigen::VectorXd& u, Eigen::VectorXd& gradient) noexcept;
  /// The paper's gradient (eqs. 55-58 with the one-step Jacobians of eqs. 69-74): each tau'(t+n)
  /// sees only the pose error at t+n+1, through dq(t+n+1)/dtau(t+n) (after an evaluation at `u`
  /// with Derivatives::OneStep or Full).
  void paper_gradient(const Eigen::VectorXd& u, Eigen::VectorXd& gradient) const noexcept;
  /// Scales the speed rows' weights (q_v, q_omega) by `scale` from the next evaluation on (1 at
  /// construction): the controller's weights after the start.
  void set_speed_weight_scale(double scale) noexcept;
  /// u clamped to the bounds.
  void project(Eigen::VectorXd& u) const noexcept;

  // The sizes.
  [[nodiscard]] int horizon() const noexcept;          ///< N
  [[nodiscard]] int steps() const noexcept;            ///< N + tail, the samples predicted
  [[nodiscard]] int corrections() const noexcept;      ///< 2N, the size of u
  [[nodiscard]] int state_size() const noexcept;       ///< the predictor's
  [[nodiscard]] int residual_count() const noexcept;   ///< the rows of r
  [[nodiscard]] int rows_per_sample() const noexcept;  ///< 3 + the speed and limit rows on
  /// Which speed rows (v, omega) and limit rows (v, omega) each sample has.
  [[nodiscard]] std::array<bool, 2> speed_rows() const noexcept;
  [[nodiscard]] std::array<bool, 2> limit_rows() const noexcept;
  [[nodiscard]] double step_s() const noexcept;  ///< Delta, the prediction step

  // What set_up() fixed.
  [[nodiscard]] const Eigen::VectorXd& present_state() const noexcept;
  /// tau_ref over the N + tail steps.
  [[nodiscard]] const std::vector<Torques>& reference_torques() const noexcept;
  /// The reference at the present sample and the N + tail predicted ones.
  [[nodiscard]] const std::vector<Pose>& reference() const noexcept;
  /// (v_r, omega_r) of each predicted sample, when there are speed rows.
  [[nodiscard]] const std::vector<Eigen::Vector2d>& reference_speed() const noexcept;
  /// The 2 pi k subtracted from every orientation error.
  [[nodiscard]] double theta_branch() const noexcept;
  [[nodiscard]] const Torques& last_applied() const noexcept;
  [[nodiscard]] const Eigen::VectorXd& lower_bounds() const noexcept;
  [[nodiscard]] const Eigen::VectorXd& upper_bounds() const noexcept;
  /// The factor on q_v and q_omega that set_speed_weight_scale() set (1 at construction).
  [[nodiscard]] double speed_weight_scale() const noexcept;

  // What the last evaluation computed.
  [[nodiscard]] const Eigen::VectorXd& residuals() const noexcept;
  /// dr/du (after Derivatives::Full). The effort and rate rows, constant, are always set.
  [[nodiscard]] const Eigen::MatrixXd& residual_jacobian() const noexcept;
  /// J_c^T J_c of the effort and rate rows, the part of J^T J that does not depend on u.
  [[nodiscard]] const Eigen::MatrixXd& constant_hessian() const noexcept;
  /// The predicted pose n = 1 .. N + tail (0: the present one).
  [[nodiscard]] Pose predicted_pose(int n) const noexcept;
  /// dq(t+n+1)/dtau(t+n) (3 x 2), n < N, after Derivatives::OneStep or Full.
  [[nodiscard]] Eigen::Matrix<double, 3, 2> one_step_jacobian(int n) const noexcept;

 private:
  struct Workspace;
  std::unique_ptr<Workspace> w_;
};

/// An optimiser of the horizon problem. PredictiveController has one for each Optimizer, and
/// takes another one in its constructor (bench/peers/ hand it Ceres, Ipopt and TinySolver).
class HorizonSolver {
 public:
  virtual ~HorizonSolver() = default;
  /// Lowers J1 of `problem` (set up for the sample) over `u`: in, the warm start within the
  /// bounds; out, the corrections to apply, within them. Fills `diagnostics` (cleared before the
  /// call; final_cost is J1 at the returned u, non-finite on failure) and returns the iterations
  /// taken. It evaluates the problem as it likes but does not set it up again (the controller
  /// reads the set-up after it). The step began at `step_start`: a solver with a time budget
  /// counts from there (and sets diagnostics.stopped_on_budget when it stops on it).
  /// Allocation-free and exception-free in a real-time loop.
  virtual int solve(HorizonProblem& problem, Eigen::VectorXd& u, PredictiveDiagnostics& diagnostics,
                    std::chrono::steady_clock::time_point step_start) noexcept = 0;
};

/// The optimiser `settings.optimizer` names, for problems of `settings` through `predictor`
/// (GaussNewtonReusedHessian is GaussNewton when the predictor has no adjoint), for one
/// controller: Gauss-Newton keeps its damping from one sample to the next. Throws
/// std::invalid_argument for RealTimeIteration, which is a controller of its own
/// (real_time_iteration.hpp), and on bad settings.
[[nodiscard]] std::unique_ptr<HorizonSolver> make_horizon_solver(const PredictiveSettings& settings,
                                                                 const Predictor& predictor);

}  // namespace anpc::control
