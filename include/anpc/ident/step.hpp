#pragma once
// One step of the posture identifier, z(k+1) = F(z(k), tau(k); w): the raw network input G(k)
// from the state (eq. 66, or the increment form of model.hpp), scaled; the network step
// (eqs. 65, 67, 11, 12); the output unscaled; the next pose composed from it (model.hpp).
// Prediction (identifier.hpp), the training rollout (rollout.hpp) and the sensitivities of
// Levenberg-Marquardt (sensitivity.hpp) all step through here.
//
// The step's derivatives, at the point a step leaves (its hidden outputs and its composition):
//   dF/dz, dF/dtau, dF/dw   as matrices, optional outputs of step();
//   dF/dz D                 for m directions D at once, without forming dF/dz (tangent());
//   (dF/dz)^T w, (dF/dtau)^T w   for one weight vector (adjoint()).
// The matrices are formed from the network's Jacobians in scaled units (nn::ElmanStepJacobians)
// chained with the scaling; the tangent and the adjoint run on the layers seen from raw z and tau
// (the scaling folded into the weights, refresh()). The two agree up to rounding
// (tests/ident/derivatives_test.cpp), not to the bit: training depends on the first, the
// controller's horizon on the second. Allocation-free and exception-free after construction.

#include <Eigen/Core>

#include "anpc/core/types.hpp"
#include "anpc/ident/model.hpp"
#include "anpc/nn/elman.hpp"

namespace anpc::ident {

/// Where each part of the state z sits (pose first, theta continuous):
///   increment form: z = (x, y, theta, o(k-1) [3], tau(k-1), ..., tau(k-H) [2H], ctx(k) [hidden]),
///                   o(k-1) the last increment in the model's coordinates (model.hpp), raw units,
///                   H the model's torque history (a step shifts the torques down by one);
///   paper form:     z = (x, y, theta, ctx(k) [hidden]).
struct StateLayout {
  static constexpr Eigen::Index kPose = 0;  ///< (x, y, theta) [3]
  Eigen::Index increment = -1;              ///< o(k-1) [3]; -1 in the paper form
  Eigen::Index previous_torque = -1;        ///< tau(k-1), ..., tau(k-H) [2H]; -1 in the paper form
  Eigen::Index torque_history = 0;          ///< H; 0 in the paper form
  Eigen::Index context = 0;                 ///< ctx(k) [hidden]
  Eigen::Index hidden = 0;
  /// First entry of z read by the fed-back inputs G(kFedBackInput..): the pose (paper form) or
  /// o(k-1), then the torques (increment form), one entry per input, in order.
  Eigen::Index fed_back = kPose;
  Eigen::Index size = 0;

  [[nodiscard]] static StateLayout of(ModelForm form, Eigen::Index hidden, int torque_history = 1);
  /// The layout of a model's state.
  [[nodiscard]] static StateLayout of(const IdentifierModel& model);
  [[nodiscard]] bool has_increment() const { return increment >= 0; }
};

/// The parts of the state a step reads besides the context, in raw units (the paper form reads
/// only the pose).
struct StepState {
  Pose pose = Pose::Zero();
  Eigen::Vector3d previous_increment = Eigen::Vector3d::Zero();
  TorqueHistory previous_taus = TorqueHistory::Zero(2);  ///< tau(k-1), ..., tau(k-H) [2H]
};

/// Where a step writes what it computes: the point at which its derivatives are taken. Views,
/// so that a rollout can keep one per sample in the columns of its matrices.
struct StepTrace {
  Eigen::Ref<Eigen::VectorXd> input;         ///< scaled G(k) [inputs]
  Eigen::Ref<Eigen::VectorXd> hidden;        ///< h(k) [hidden]
  Eigen::Ref<Eigen::VectorXd> output;        ///< scaled O(k) [3]
  Eigen::Ref<Eigen::VectorXd> raw_output;    ///< o(k) or q_m(k+1), raw [3]
  Eigen::Ref<Eigen::VectorXd> next_context;  ///< ctx(k+1) [hidden]; must not alias `context`
};

/// The step from its parts: fills `trace` and returns the next pose; when given,
/// `d_next_d_pose` and `d_next_d_output` receive the composition's Jacobians (next_pose).
Pose step_forward(const IdentifierModel& model, const StepState& state, const Torques& tau,
                  const Eigen::Ref<const Eigen::VectorXd>& context, StepTrace trace,
                  Eigen::Matrix3d* d_next_d_pose = nullptr,
                  Eigen::Matrix3d* d_next_d_output = nullptr) noexcept;

/// Optional outputs of IdentifierStep::step; each, when given, already has its size.
struct StepJacobians {
  Eigen::MatrixXd* d_next_d_state = nullptr;    ///< dF/dz [n x n]
  Eigen::MatrixXd* d_next_d_tau = nullptr;      ///< dF/dtau [n x 2]
  Eigen::MatrixXd* d_next_d_weights = nullptr;  ///< dF/dw at fixed z [n x parameters]
};

/// The step on the whole state z, with its model and workspace.
class IdentifierStep {
 public:
  /// Allocates the workspace. Throws std::invalid_argument when the model is unusable.
  explicit IdentifierStep(IdentifierModel model);

  [[nodiscard]] const StateLayout& layout() const { return layout_; }
  [[nodiscard]] const IdentifierModel& model() const { return model_; }
  /// The network's weights, to change them in place; call refresh() after.
  [[nodiscard]] nn::ElmanNetwork& network() noexcept { return model_.network; }
  /// The layers seen from raw z and tau, after any change of the weights.
  void refresh() noexcept;

  /// z_next = F(z, tau) and the Jacobians asked for. `z_next` may be `z`.
  void step(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
            Eigen::Ref<Eigen::VectorXd> z_next, const StepJacobians& jacobians = {}) const noexcept;
  /// z_next = F(z, tau) and d_next_d_u = dF/dz d_state_d_u [n x m] (must not alias
  /// d_state_d_u), and dF/dtau when given.
  void tangent(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
               Eigen::Ref<Eigen::VectorXd> z_next,
               const Eigen::Ref<const Eigen::MatrixXd>& d_state_d_u,
               Eigen::Ref<Eigen::MatrixXd> d_next_d_u,
               Eigen::MatrixXd* d_next_d_tau) const noexcept;
  /// w_state = (dF/dz)^T w_next and w_tau = (dF/dtau)^T w_next (w_state must not alias w_next).
  void adjoint(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
               const Eigen::Ref<const Eigen::VectorXd>& w_next, Eigen::Ref<Eigen::VectorXd> w_state,
               Torques& w_tau) const noexcept;

  // The point of the last step (scaled G(k), h(k), scaled O(k)).
  [[nodiscard]] const Eigen::VectorXd& input() const { return input_; }
  [[nodiscard]] const Eigen::VectorXd& hidden() const { return hidden_; }
  [[nodiscard]] const Eigen::VectorXd& output() const { return output_; }

 private:
  /// step_forward from z: fills the trace buffers and returns the next pose.
  Pose forward(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
               Eigen::Matrix3d* d_next_d_pose, Eigen::Matrix3d* d_next_d_output) const noexcept;
  /// Writes the state after forward() (z_next may be the z it read).
  void write_next(const Eigen::Ref<const Eigen::VectorXd>& z, const Pose& next, const Torques& tau,
                  Eigen::Ref<Eigen::VectorXd> z_next) const noexcept;
  void state_jacobian(const Eigen::Matrix3d& d_next_d_pose, const Eigen::Matrix3d& d_next_d_output,
                      Eigen::MatrixXd& jx) const noexcept;
  void torque_jacobian(const Eigen::Matrix3d& d_next_d_output, Eigen::MatrixXd& ju) const noexcept;
  void weight_jacobian(const Eigen::Ref<const Eigen::VectorXd>& z,
                       const Eigen::Matrix3d& d_next_d_output, Eigen::MatrixXd& jw) const noexcept;

  IdentifierModel model_;
  StateLayout layout_;
  // Workspace (mutable: the steps are const for the caller but reuse these).
  mutable Eigen::VectorXd input_, hidden_, output_, next_context_;
  mutable Eigen::Vector3d raw_output_ = Eigen::Vector3d::Zero();  // o(k) or q_m(k+1), raw
  mutable nn::ElmanStepJacobians jacobians_;
  mutable Eigen::MatrixXd d_output_d_state_;    // do(k)/dz, raw [3 x n]
  mutable Eigen::MatrixXd d_output_d_weights_;  // do(k)/dw, raw [3 x parameters]
  mutable Eigen::VectorXd slope_;               // f'(net) [hidden]
  mutable Eigen::VectorXd hidden_work_;         // [hidden]
  mutable Eigen::VectorXd unit_output_, unit_context_, d_input_, d_context_, weight_row_;
  // The layers seen from raw z and tau (the input scaling folded in, the output scaling too):
  // first layer on the fed-back slots [hidden x (inputs - 2)] and on the torques [hidden x 2],
  // output layer [3 x hidden], direct connection on the fed-back slots and on the torques.
  Eigen::MatrixXd vh_fed_, vh_tau_, w_out_, d_fed_, d_tau_;
};

}  // namespace anpc::ident
