#pragma once
// The posture identifier as the controller's predictor (control::Predictor): the trained
// network in its form, its recurrent state, its step Jacobians and the online adaptation.
//
// State z (pose first, theta continuous):
//   increment form: z = (x, y, theta, o(k-1) [3], tau_R(k-1), tau_L(k-1), ctx(k) [hidden])
//                   o(k-1): the last increment in the model's coordinates (model.hpp), raw units
//   paper form:     z = (x, y, theta, ctx(k) [hidden])
// step(z, tau) runs one network step (eqs. 65, 67, 11, 12) and composes the pose; its Jacobians
// are analytic (the network's step Jacobians chained with the scaling and the composition).
//
// observe(q(k+1), tau(k)) is the series-parallel update: the network steps from the present
// state, then the pose (and the last increment) are replaced by the measurement. With adaptation
// on, it also takes one gradient step on the one-step error of that prediction (eq. 13 for one
// pattern, the paper's online training; the context is held, as in eqs. 14-22). Allocation-free
// and exception-free after construction.

#include <Eigen/Core>

#include "anpc/control/predictor.hpp"
#include "anpc/ident/model.hpp"

namespace anpc::ident {

/// Online adaptation, one update per observe from the newest measured pose (series-parallel).
///   Gradient: one gradient step on 1/2 |O - O*|^2 (scaled) w.r.t. every weight, the paper's
///             online training. Slow here: the loss is badly conditioned (the torque-sum input that
///             carries the mass is small next to the others), see docs/identification.md.
///   RecursiveLeastSquares (default): recursive least squares with forgetting on the output layer
///             (W, Wb, D), which enters the outputs linearly: the same one-step error, minimised
///             with its own curvature instead of a fixed step. The first layer is held.
struct AdaptationSettings {
  enum class Method { Gradient, RecursiveLeastSquares };
  bool enabled = false;  ///< the issue's `adapt`
  Method method = Method::RecursiveLeastSquares;
  double learning_rate = 0.02;        ///< Gradient: step on the scaled one-step loss
  double gradient_clip = 1.0;         ///< Gradient: norm limit of each step's gradient
  double forgetting = 0.98;           ///< RLS: weight of the past per sample, in (0, 1]
  double initial_covariance = 0.1;    ///< RLS: P(0) = this * I (trust in the offline weights)
  double max_covariance_trace = 1e3;  ///< RLS: no forgetting above this (no wind-up)
  void validate() const;              ///< throws std::invalid_argument
};

class PostureIdentifier final : public control::Predictor {
 public:
  /// Throws std::invalid_argument when the model or the settings are unusable.
  explicit PostureIdentifier(IdentifierModel model, AdaptationSettings adaptation = {});

  [[nodiscard]] int state_size() const override { return state_size_; }
  void reset(const Pose& initial) override;
  void observe(const Pose& measured, const Torques& last_applied) noexcept override;
  void current_state(Eigen::Ref<Eigen::VectorXd> z) const noexcept override;
  void step(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
            Eigen::Ref<Eigen::VectorXd> z_next, Eigen::MatrixXd* d_next_d_state,
            Eigen::MatrixXd* d_next_d_tau) const noexcept override;
  /// The network's tangent step: the directions go through the first layer, the slopes, the
  /// output layer and the pose composition (no n x n Jacobian is formed).
  void step_sensitivity(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                        Eigen::Ref<Eigen::VectorXd> z_next,
                        const Eigen::Ref<const Eigen::MatrixXd>& d_state_d_u,
                        Eigen::Ref<Eigen::MatrixXd> d_next_d_u,
                        Eigen::MatrixXd* d_next_d_tau) const noexcept override;
  /// The transpose of step_sensitivity's chain, layer by layer (about 3 x 135 multiply-adds for
  /// the default network, one direction's worth of work, and one forward step).
  bool step_adjoint(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                    const Eigen::Ref<const Eigen::VectorXd>& w_next,
                    Eigen::Ref<Eigen::VectorXd> w_state, Torques& w_tau) const noexcept override;

  /// Increment form in arc coordinates: o(k-1) / Ts, the arc length and heading change of the
  /// last sample over its duration (the mean v and omega on an arc of constant curvature). Other
  /// forms return false.
  bool mean_velocity(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& last_tau,
                     Eigen::Vector2d& velocity,
                     Eigen::MatrixXd* d_velocity_d_state) const noexcept override;

  /// tau(k-1) in the increment form; none in the paper form.
  [[nodiscard]] std::pair<int, int> torque_entries() const override {
    return previous_torque_offset_ < 0 ? std::pair{0, 0} : std::pair{previous_torque_offset_, 2};
  }

  // ---- Layout of z -------------------------------------------------------------------------
  /// First index of o(k-1), of tau(k-1) (increment form; -1 in the paper form) and of ctx(k).
  [[nodiscard]] int increment_offset() const { return increment_offset_; }
  [[nodiscard]] int previous_torque_offset() const { return previous_torque_offset_; }
  [[nodiscard]] int context_offset() const { return context_offset_; }

  [[nodiscard]] const IdentifierModel& model() const { return model_; }
  [[nodiscard]] const AdaptationSettings& adaptation() const { return adaptation_; }
  /// Throws std::invalid_argument on bad settings.
  void set_adaptation(const AdaptationSettings& adaptation);
  /// The one-step prediction q_m(k+1) made by the last observe, before the measurement replaced
  /// it, and its squared error |q_m - q|^2 (theta wrapped).
  [[nodiscard]] const Pose& last_prediction() const { return last_prediction_; }
  [[nodiscard]] double last_prediction_error() const { return last_error_; }
  /// Ok, or InvalidInput when the last observe got a non-finite measurement or torque (the
  /// state was kept), or NonFinite when the network produced one (the measurement was taken).
  [[nodiscard]] Status last_status() const { return status_; }

 private:
  /// The network step from z under tau (eqs. 65, 67, 11, 12): fills input_, hidden_,
  /// output_, increment_, next_context_ and returns the next pose.
  Pose forward(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
               Eigen::Matrix3d* d_next_d_pose, Eigen::Matrix3d* d_next_d_output) const noexcept;
  /// Writes the state after forward() (z_next may be the z it read).
  void write_next(const Pose& next, const Torques& tau,
                  Eigen::Ref<Eigen::VectorXd> z_next) const noexcept;
  /// dF/dtau (n x 2) after forward(), with slope_ set from its hidden units.
  void torque_jacobian(const Eigen::Matrix3d& d_next_d_output, Eigen::MatrixXd& ju) const noexcept;
  /// The weights in raw units for step_sensitivity, after any change of the weights.
  void refresh_scaled_weights() noexcept;
  void adapt(const Eigen::Vector3d& target_raw) noexcept;
  void adapt_recursive_least_squares(const Eigen::Vector3d& target_raw) noexcept;

  IdentifierModel model_;
  AdaptationSettings adaptation_;
  int state_size_ = 0;
  int increment_offset_ = -1, previous_torque_offset_ = -1, context_offset_ = 3;
  Eigen::VectorXd z_;  // present state
  Pose last_prediction_ = Pose::Zero();
  double last_error_ = 0.0;
  Status status_ = Status::Ok;

  // Workspace (mutable: step() is const for the caller but reuses these).
  mutable Eigen::VectorXd raw_input_, input_, hidden_, output_, next_context_;
  mutable nn::ElmanStepJacobians jacobians_;
  mutable Eigen::MatrixXd d_output_d_state_;                     // do(k)/dz, raw [3 x n]
  mutable Eigen::Vector3d increment_ = Eigen::Vector3d::Zero();  // o(k), raw
  mutable Eigen::VectorXd slope_;                                // f'(net) [hidden]
  mutable Eigen::VectorXd hidden_work_;                          // [hidden]
  // The layers seen from raw z and tau (the input scaling folded in, the output scaling too):
  // first layer on the fed-back slots [hidden x (inputs - 2)] and on the torques [hidden x 2],
  // output layer [3 x hidden], direct connection on the fed-back slots and on the torques.
  Eigen::MatrixXd vh_fed_, vh_tau_, w_out_, d_fed_, d_tau_;
  Eigen::VectorXd z_next_, gradient_, d_input_, d_context_, zero_context_, d_output_;
  Eigen::MatrixXd covariance_;  // RLS P over the regressor (h, 1, G) [f x f]
  Eigen::VectorXd regressor_, gain_, covariance_regressor_;
};

}  // namespace anpc::ident
