#pragma once
// Linear tracking-error model predictive control after Klancar and Skrjanc (2007),
// "Tracking-error model-based predictive control for mobile robots in real time".
//
// The tracking error in the robot frame e = (e_x, e_y, e_theta) obeys, linearised about the
// reference (v_r, omega_r):
//   e_x' = omega_r e_y + u_1,   e_y' = -omega_r e_x + v_r e_theta,   e_theta' = u_2
// with u = (v_r cos(e_theta) - v, omega_r - omega). Two prediction models are offered:
//  - Kinematic (Klancar and Skrjanc's): u is the decision variable, i.e. the velocities are
//    assumed to follow the command at once; the first velocity command goes to the same torque
//    stage as the Kanayama baseline.
//  - VelocityAugmented (default): the velocity errors eps = (v_r - v, omega_r - omega) become
//    states, driven by the wheel torques through the nominal model,
//      eps_v' = -(tau'_R + tau'_L) / (M r),   eps_omega' = -L (tau'_L - tau'_R) / (2 r I),
//    where tau = tau_ref + tau' and tau_ref gives the reference accelerations. The decision
//    variables are the feedback torques tau' (the paper's tau', eqs. 37-38), so the MPC predicts
//    the torque-to-pose dynamics of the torque-driven plant, including its lag at large Ts.
// Each model is discretised exactly (zero-order hold, matrix exponential) along the reference
// window, so it varies over the horizon. The cost
//   J = 1/2 sum_{i=1..N} z_i' Q z_i + 1/2 sum_{i=0..N-1} u_i' R u_i
// is minimised in closed form by batch least squares (normal equations, Cholesky); with torque
// limits and the augmented model, as a box-constrained QP on the torques (projected
// primal active set from the clipped unconstrained solution). The first input is applied.

#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "anpc/control/baselines/estimated_state.hpp"
#include "anpc/control/baselines/torque_stage.hpp"
#include "anpc/control/context.hpp"
#include "anpc/control/controller.hpp"
#include "anpc/control/motion_limits.hpp"
#include "anpc/core/option.hpp"
#include "anpc/plant/robot.hpp"

namespace anpc::control {

enum class MpcModel {
  Kinematic,          ///< Klancar and Skrjanc's 3-state error model, velocity inputs
  VelocityAugmented,  ///< 5-state model with the velocity errors, torque inputs
};
/// "kinematic", "velocity-augmented".
[[nodiscard]] std::string_view to_string(MpcModel m);
[[nodiscard]] std::optional<MpcModel> mpc_model_from_string(std::string_view s);

struct LinearMpcSettings {
  MpcModel model = MpcModel::VelocityAugmented;
  int horizon = 10;  ///< N, prediction steps
  /// Q on (e_x [m], e_y [m], e_theta [rad]).
  Eigen::Vector3d pose_weight{1.0, 1.0, 0.03};
  /// Q on (v_r - v [m/s], omega_r - omega [rad/s]); used by the augmented model only.
  Eigen::Vector2d velocity_weight{0.0, 0.0};
  /// R on the inputs: (tau'_R, tau'_L) [N m] for the augmented model, (u_1 [m/s], u_2 [rad/s])
  /// for the kinematic model. Must be > 0.
  Eigen::Vector2d input_weight{1.0, 1.0};
  double velocity_loop_gain = 1.0;  ///< torque stage of the kinematic model, in (0, 1]
  int qp_max_iterations = 100;      ///< box-QP: active-set changes at most

  /// Defaults tuned for the kinematic model (docs/baselines.md).
  [[nodiscard]] static LinearMpcSettings kinematic();
  /// Throws std::invalid_argument naming the offending setting: its row of linear_mpc_options(),
  /// or qp_max_iterations (>= 1, not a scenario key).
  void validate() const;
};

/// The settings' table (a scenario's `controller.linear_mpc` mapping); validate() checks against
/// it. `model` comes first: choosing the kinematic model resets the other settings to
/// LinearMpcSettings::kinematic() before they are read.
[[nodiscard]] std::span<const Option<LinearMpcSettings>> linear_mpc_options();

class LinearMpc final : public Controller {
 public:
  using Settings = LinearMpcSettings;
  static constexpr int kStates = 5;  ///< the kinematic model leaves the two velocity states zero
  static constexpr int kInputs = 2;
  using StateMatrix = Eigen::Matrix<double, kStates, kStates>;
  using InputMatrix = Eigen::Matrix<double, kStates, kInputs>;
  using State = Eigen::Matrix<double, kStates, 1>;

  /// The context's nominal model is what the prediction and the torque stage use; the velocity
  /// command is clamped to its speed limits (the kinematic model) and the torques pass through
  /// limit_motion(). Throws std::invalid_argument on a bad context or settings. Allocates the
  /// workspace for N.
  explicit LinearMpc(const ControlContext& context = {}, Settings settings = {});

  void reset(const Pose& initial_pose) override;
  /// Allocation-free and exception-free. Non-finite input: zero torque, Status::InvalidInput.
  /// With the box-QP: Status::MaxIterations at the iteration limit (the output is feasible).
  /// Estimates the pose and velocity from the measurement, then applies control().
  Status step(const ControlInput& input, ControlOutput& output) noexcept override;
  /// The MPC on a given pose and velocity (v [m/s], omega [rad/s]) and the input's reference.
  Status control(const Pose& pose, const Eigen::Vector2d& velocity, const ControlInput& input,
                 ControlOutput& output) noexcept;
  [[nodiscard]] const baselines::EstimatedState& estimated_state() const { return *state_; }
  /// N + 1: the reference accelerations over the N predicted samples need N + 2 poses.
  [[nodiscard]] int horizon() const override { return settings_.horizon + 1; }
  [[nodiscard]] std::string_view name() const override { return "linear_mpc"; }
  [[nodiscard]] const ControlContext& context() const { return context_; }
  [[nodiscard]] const Settings& settings() const { return settings_; }

  // The problem of the last step, for inspection and tests.
  /// Inputs u_0 .. u_{N-1} (2N) the last step chose.
  [[nodiscard]] std::span<const double> last_inputs() const;
  /// Box on the inputs of the last step (infinite without active limits on the augmented model).
  [[nodiscard]] std::span<const double> last_lower() const;
  [[nodiscard]] std::span<const double> last_upper() const;
  /// J of the last step's problem for any inputs (2N), evaluated by simulating the discretised
  /// model step by step (not from the batch matrices).
  [[nodiscard]] double evaluate_cost(std::span<const double> inputs) const;
  [[nodiscard]] const State& last_initial_state() const { return z0_; }
  [[nodiscard]] const StateMatrix& transition(int i) const {
    return a_[static_cast<std::size_t>(i)];
  }
  [[nodiscard]] const InputMatrix& input_matrix(int i) const {
    return b_[static_cast<std::size_t>(i)];
  }

 private:
  void discretise_horizon(std::span<const Pose> reference);
  void build_batch();
  int solve_box_qp();

  ControlContext context_;
  Settings settings_;
  std::unique_ptr<baselines::EstimatedState> state_;
  // Workspace, sized at construction.
  std::vector<StateMatrix> a_;    // N discrete transitions
  std::vector<InputMatrix> b_;    // N discrete input matrices
  std::vector<Torques> tau_ref_;  // N feedforward torques (augmented model)
  State z0_ = State::Zero();
  State q_diagonal_ = State::Zero();
  Eigen::VectorXd z_free_;         // 5N: predicted states with zero inputs
  Eigen::MatrixXd gamma_;          // 5N x 2N: states as a function of the inputs
  Eigen::MatrixXd q_gamma_;        // 5N x 2N: Q times gamma
  Eigen::MatrixXd hessian_;        // 2N x 2N
  Eigen::VectorXd gradient_;       // 2N: at zero inputs
  Eigen::VectorXd inputs_;         // 2N
  Eigen::VectorXd lower_, upper_;  // 2N
  Eigen::LLT<Eigen::MatrixXd> cholesky_;
  Eigen::MatrixXd qp_matrix_;       // 2N x 2N: box-QP reduced system (leading block used)
  Eigen::VectorXd qp_rhs_;          // 2N
  std::vector<Eigen::Index> free_;  // 2N: box-QP free variables
  std::vector<int> bound_;          // 2N: -1 at lower, +1 at upper, 0 free
};

/// Zero-order-hold discretisation of x' = A x + B u over ts: (exp(A ts), int_0^ts exp(A s) ds B),
/// by Taylor series of exp(A h) and its integral on a halved interval, doubled back up.
void discretise_zoh(const LinearMpc::StateMatrix& a_continuous,
                    const LinearMpc::InputMatrix& b_continuous, double ts_s,
                    LinearMpc::StateMatrix& a_discrete, LinearMpc::InputMatrix& b_discrete);

}  // namespace anpc::control
