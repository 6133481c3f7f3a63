#pragma once
// The feedforward neural controller of section III.B (eqs. 23-33): an MLP (8-11-2 by default)
// giving the steady-state torques tau_ref = (tau_ref_R, tau_ref_L) [N m], trained offline through
// the posture identifier (fig. 6; learning/feedforward_training.hpp) and adapted online. This
// header is its inference only. docs/feedforward.md measures the choices.
//
// Inputs x(k) [8], two forms (the paper does not list its inputs):
//   increment (default): [o_des(k) [3], o_des(k) - o(k-1) [3], s_des(k+1) - s_des(k),
//                         dtheta_des(k+1) - dtheta_des(k)]
//       o_des(k) = p(k) -> q_r(k+1), o(k-1) = p(k-1) -> p(k): pose increments in the robot frame
//       (plant::arc_increment, plant/kinematics.hpp: arc length s, lateral offset, heading change
//       dtheta), and how the reference's arc length and heading change differ over the sample
//       after (the velocity the robot must leave sample k with: the model inverse's
//       look-ahead). Differences rather than the increments themselves, because the torques
//       are about proportional to them. An inverse model of the identifier's increment form; it
//       does not depend on where the robot is or which way it faces, and it is not recursive
//       in its own torques.
//   paper:  [x_r(k+1), y_r(k+1), theta_r(k+1), x(k), y(k), theta(k), tau_R(k-1), tau_L(k-1)]
//       the shape of an inverse model: desired next pose, present pose, last torques (the
//       headings wrapped); tau(k-1) is the feedforward's previous output (or, at sample k
//       with PresentState::Measured, the torques applied).
// p(k) is the presumed present pose: for the samples after k the reference (steady state: the
// robot on the reference); at sample k itself either the same (PresentState::Reference,
// default) or the measurement (PresentState::Measured).

#include <Eigen/Core>
#include <array>
#include <span>
#include <string_view>

#include "anpc/control/feedforward.hpp"
#include "anpc/control/predictor.hpp"
#include "anpc/nn/mlp.hpp"

namespace anpc::control {

enum class FeedforwardInputs { Increment, Paper };
[[nodiscard]] std::string_view to_string(FeedforwardInputs inputs);

/// What the MLP is told about sample k itself (the later samples always presume the reference).
enum class PresentState { Reference, Measured };
[[nodiscard]] std::string_view to_string(PresentState present);

inline constexpr Eigen::Index kFeedforwardInputs = 8;
/// Where tau(k-1) sits in the MLP's input (paper form).
inline constexpr Eigen::Index kFeedforwardPreviousTorque = 6;

/// The raw (unscaled) MLP input x(k) [8] for the presumed poses p(k-1), p(k), the desired
/// poses q_r(k+1), q_r(k+2) and the last torques (each form uses what it needs).
void feedforward_input(FeedforwardInputs form, const Pose& previous, const Pose& present,
                       const Pose& desired_next, const Pose& desired_after,
                       const Torques& previous_tau, Eigen::Ref<Eigen::VectorXd> x) noexcept;
/// The increment form's x(k) from the three increments it is made of: p(k-1) -> p(k) (before),
/// p(k) -> q_r(k+1) (desired) and q_r(k+1) -> q_r(k+2) (after), each an arc_increment. Along a
/// reference window consecutive samples share two of them.
void increment_feedforward_input(const Eigen::Vector3d& before, const Eigen::Vector3d& desired,
                                 const Eigen::Vector3d& after,
                                 Eigen::Ref<Eigen::VectorXd> x) noexcept;

/// Affine scaling, part of the trained model: scaled = (raw - offset) / scale for the inputs,
/// tau = offset + scale * output for the outputs.
struct FeedforwardScaling {
  Eigen::VectorXd input_offset = Eigen::VectorXd::Zero(kFeedforwardInputs);
  Eigen::VectorXd input_scale = Eigen::VectorXd::Ones(kFeedforwardInputs);
  Torques output_offset = Torques::Zero();
  Torques output_scale = Torques::Ones();  ///< [N m]
};

/// A trained feedforward controller: the network, its input form and scaling.
struct FeedforwardModel {
  FeedforwardInputs inputs = FeedforwardInputs::Increment;
  double sample_time_s = 0.5;
  nn::Mlp network{nn::MlpTopology{}};
  FeedforwardScaling scaling;
  /// Throws std::invalid_argument when the sizes, the scaling or the sample time are unusable.
  void validate() const;
};

/// Online adaptation and the present state, chosen at run time.
///   adapt: after each sample, one normalised gradient step (NLMS) of the MLP's weights on the
///   one-step tracking error e(k) = q_r(k) - q(k) (eq. 27, measured), carried back to the
///   torque of sample k-1 through the identifier's J = d q(k) / d tau(k-1) at the state of k-1
///   (eqs. 24-33 for one pattern). With G = J d tau / d weights, the step is
///   gain * G^T W e / (|W^1/2 G|^2 + eps): `gain` is the fraction of the error the step would
///   remove if the model were linear, whatever the units. Needs a predictor. Off by default:
///   behind the predictive controller it measured no better (docs/feedforward.md).
struct NeuralFeedforwardSettings {
  PresentState present = PresentState::Reference;
  bool adapt = false;
  double adaptation_gain = 0.1;  ///< NLMS gain, in [0, 1]
  double max_step = 0.05;        ///< norm limit of one weight change (scaled weights)
  double theta_weight = 1.0;     ///< weight of e_theta^2 against ex^2 + ey^2 [m^2/rad^2]
  /// Calls per model step, m >= 1: the controller calls m times per step of the model (its
  /// window read every m samples, PredictiveSettings::prediction_step_s), so the previous
  /// sample the model's inputs need is the call m back. Adaptation needs m = 1.
  int stride = 1;
  void validate() const;  ///< throws std::invalid_argument naming the setting
};

class NeuralFeedforward final : public Feedforward {
 public:
  /// `predictor` (the posture identifier, or any predictor with torque Jacobians) is needed for
  /// online adaptation only and must outlive this object; nullptr turns adaptation off. Throws
  /// std::invalid_argument on a bad model or settings. Allocates its workspace once.
  NeuralFeedforward(FeedforwardModel model, const Predictor* predictor,
                    NeuralFeedforwardSettings settings = {});

  void reset(const Pose& initial) override;
  /// tau_ref for samples k .. k + out.size() - 1; needs out.size() + 2 reference poses (the
  /// later entries hold the last value otherwise). Non-finite inputs give zero torques.
  /// Increment form: when the window is the last call's shifted by one sample (bit for bit) and
  /// the weights have not changed since, samples k + 1 .. k + out.size() - 2 are the last call's
  /// torques for them (their inputs are the same), and only samples k and k + out.size() - 1
  /// make a forward pass; the result is the same to the last bit (tests/control).
  void reference_torques(const ControlInput& input, std::span<Torques> out) noexcept override;
  /// Ends sample k: adapts the weights (when on) and records the present reference, measurement
  /// and tau_ref(k) as the previous sample's for the next call. Call it once per sample after
  /// reference_torques (PredictiveController does), also with adaptation off.
  void adapt(const ControlInput& input, const Torques& applied) noexcept override;
  [[nodiscard]] std::string_view name() const override { return "neural"; }

  [[nodiscard]] const FeedforwardModel& model() const { return model_; }
  [[nodiscard]] const NeuralFeedforwardSettings& settings() const { return settings_; }
  /// Ok, or InvalidInput / NonFinite when the last reference_torques fell back to zero somewhere.
  [[nodiscard]] Status last_status() const { return status_; }
  /// Online adaptation steps taken since reset.
  [[nodiscard]] long adaptation_steps() const { return adaptation_steps_; }
  /// Calls since reset whose later samples came from the last call's (see reference_torques).
  [[nodiscard]] long reused_windows() const { return reused_windows_; }

 private:
  /// One forward pass from raw input x_raw_: returns the torques (zero if non-finite).
  bool evaluate(Torques& tau) noexcept;

  FeedforwardModel model_;
  const Predictor* predictor_;
  NeuralFeedforwardSettings settings_;
  Status status_ = Status::Ok;
  long adaptation_steps_ = 0;

  // What each of the last m calls left (set by adapt), at slot call % m: the one m calls back
  // is the previous sample of the model's step.
  struct Record {
    bool valid = false;
    Pose reference = Pose::Zero();
    Pose measured = Pose::Zero();
    Torques tau_ref = Torques::Zero();
  };
  std::vector<Record> records_;
  long calls_ = 0;  // adapt calls since reset
  [[nodiscard]] Record& record() {
    return records_[static_cast<std::size_t>(calls_ % settings_.stride)];
  }
  // The pass that produced tau_ref(k) in the last reference_torques, and the one of k-1 with
  // the identifier's torque Jacobian there (for adaptation).
  bool have_pending_ = false, have_adaptable_ = false;
  Torques pending_tau_ref_ = Torques::Zero();
  Eigen::VectorXd pending_input_, pending_hidden_;      // [8], [hidden]
  Eigen::VectorXd adaptable_input_, adaptable_hidden_;  // [8], [hidden]
  Eigen::Matrix<double, 3, 2> adaptable_jacobian_ = Eigen::Matrix<double, 3, 2>::Zero();

  // The steps of reference_torques.
  void present_sample(const ControlInput& input, Torques& tau) noexcept;
  void later_samples(std::span<const Pose> ref, std::size_t from, std::span<Torques> out) noexcept;
  void remember_window(std::span<const Pose> ref, std::span<const Torques> out) noexcept;
  [[nodiscard]] bool window_is_shifted(std::span<const Pose> reference,
                                       std::size_t samples) const noexcept;

  // The last call's window and torques (increment form; see reference_torques), up to the
  // longest a predictive controller asks for: N + tail samples, each at most 50.
  static constexpr std::size_t kCachedSamples = 100;
  std::size_t cached_samples_ = 0;  // 0: nothing kept (else >= 3)
  long cached_adaptation_steps_ = 0;
  long reused_windows_ = 0;
  std::array<Pose, kCachedSamples + 1> cached_reference_{};  // the last window's poses 1 ..
  std::array<Torques, kCachedSamples> cached_torques_{};
  // The before and desired increments of the next sample (see later_samples).
  Eigen::Vector3d last_desired_ = Eigen::Vector3d::Zero(), last_after_ = last_desired_;

  // Workspace.
  Eigen::VectorXd x_raw_, x_, hidden_, output_, d_input_, gradient_;
  Eigen::MatrixXd d_tau_d_weights_;  // 2 x parameters
  Eigen::VectorXd z_, z_next_;
  Eigen::MatrixXd d_next_d_tau_;  // nz x 2
};

}  // namespace anpc::control
