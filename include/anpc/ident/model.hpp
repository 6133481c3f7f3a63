#pragma once
// The posture identifier's model: one modified Elman network (nn::ElmanNetwork, eqs. 10-12,
// 65-68) in one of two forms, with the scaling of its inputs and outputs and a record of how it
// was trained.
//
//   paper:     G(k) = [tau_R(k), tau_L(k), x(k), y(k), theta(k)]  ->  q_m(k+1)          (eq. 66)
//   increment: G(k) = [tau_R(k), tau_L(k), o(k-1), tau(k-1), ..., tau(k-H)]  ->  o(k)
//              with o(k) the pose increment over sample k in a frame fixed to the robot, the
//              pose recovered by composing the increments: q(k+1) = q(k) (+) o(k), and H the
//              torque history (1 by default).
//
// The increment form does not depend on where the robot is or which way it faces, and the
// previous increment and torques make the velocity (a hidden state) observable: without
// disturbance, the arc length and heading change over a sample are exactly linear in the
// previous ones and the previous and present torques. A motor lag is one more state per wheel:
// the torque the motors apply at the start of a sample depends on the command before the last,
// so the arc length and heading change are linear in o(k-1) and tau(k), tau(k-1), tau(k-2), and
// H = 2 represents it (choose_torque_history in training.hpp picks H from the data). Two
// coordinate systems for o:
//   robot_frame: (R(theta_k)^T (p(k+1) - p(k)), theta(k+1) - theta(k)), the literal one;
//   arc:         the chord expressed in the robot frame at mid-sample, R(theta_k + dtheta/2)^T
//                (p(k+1) - p(k)) = (u, w), written as (u / sinc(dtheta / 2), w, dtheta). On an
//                arc of constant curvature the first is the arc length and w is zero, so all
//                three are nearly linear in the inputs (robot_frame's lateral component is
//                about arc length * dtheta / 2, a product the network must learn).

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "anpc/core/types.hpp"
#include "anpc/nn/elman.hpp"

namespace anpc::ident {

enum class ModelForm { Paper, Increment };
enum class IncrementCoordinates { RobotFrame, Arc };

[[nodiscard]] std::string_view to_string(ModelForm form);
[[nodiscard]] std::string_view to_string(IncrementCoordinates coordinates);
[[nodiscard]] std::optional<ModelForm> model_form_from_string(std::string_view s);
[[nodiscard]] std::optional<IncrementCoordinates> increment_coordinates_from_string(
    std::string_view s);

/// The longest torque history the increment form takes.
inline constexpr int kMaxTorqueHistory = 4;
/// The previous torques tau(k-1), ..., tau(k-H) stacked [2H], without allocation.
using TorqueHistory = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 2 * kMaxTorqueHistory, 1>;

/// Network inputs of a form: 5 (paper) or 5 + 2 H (increment, H the torque history).
[[nodiscard]] Eigen::Index input_count(ModelForm form, int torque_history = 1);
inline constexpr Eigen::Index kOutputs = 3;
/// Where the fed-back quantity (the pose or the previous increment) sits in G.
inline constexpr Eigen::Index kFedBackInput = 2;
/// Where the previous torques sit in G (increment form): tau(k-h) at kPreviousTorqueInput + 2(h-1).
inline constexpr Eigen::Index kPreviousTorqueInput = 5;

/// Affine scaling of the network's inputs and outputs: scaled = (raw - offset) / scale.
/// The fed-back slots of G share the scaling of the outputs they are fed from, so that the
/// parallel configuration feeds the scaled outputs back unchanged.
struct Scaling {
  Eigen::VectorXd input_offset, input_scale;    ///< [inputs]
  Eigen::VectorXd output_offset, output_scale;  ///< [3]
  /// Identity scaling for a form.
  [[nodiscard]] static Scaling identity(ModelForm form, int torque_history = 1);
};

/// How a model was trained (recorded in the model file).
struct TrainingRecord {
  std::string optimizer = "none";
  std::uint64_t seed = 0;
  int training_samples = 0;
  int validation_samples = 0;
  int series_parallel_epochs = 0;
  int parallel_epochs = 0;
  double series_parallel_loss = 0.0;  ///< final training loss of each phase
  double parallel_loss = 0.0;
  double validation_loss = 0.0;  ///< best validation loss of the last phase
  double training_seconds = 0.0;
};

struct IdentifierModel {
  ModelForm form = ModelForm::Increment;
  IncrementCoordinates coordinates = IncrementCoordinates::Arc;  ///< increment form only
  double sample_time_s = 0.5;
  /// H, the previous torques in G (increment form, 1..kMaxTorqueHistory); the paper form has none.
  int torque_history = 1;
  nn::ElmanNetwork network;
  Scaling scaling;
  TrainingRecord training;

  /// An untrained model: the form's topology with `hidden` units (and D when `direct`), weights
  /// and alpha, beta drawn from `seed`, identity scaling.
  [[nodiscard]] static IdentifierModel untrained(ModelForm form, IncrementCoordinates coordinates,
                                                 Eigen::Index hidden, bool direct,
                                                 double sample_time_s, std::uint64_t seed,
                                                 int torque_history = 1);
  /// The network inputs of this model's form and torque history.
  [[nodiscard]] Eigen::Index inputs() const { return input_count(form, torque_history); }
  /// Throws std::invalid_argument when the network, the scaling and the form do not fit.
  void validate() const;
};

// ---- The forms, in raw units -------------------------------------------------------------------

/// The raw network input G(k) (before scaling) [input_count(form, H)], with `previous_taus`
/// tau(k-1), ..., tau(k-H) stacked [2H] (the paper form reads none).
void raw_input(ModelForm form, const Torques& tau, const Pose& pose,
               const Eigen::Vector3d& previous_increment,
               const Eigen::Ref<const Eigen::VectorXd>& previous_taus,
               Eigen::Ref<Eigen::VectorXd> g);

/// The increment o of the transition pose -> next in the given coordinates (the angle difference
/// is wrapped, so a measurement wrapped into (-pi, pi] works too).
[[nodiscard]] Eigen::Vector3d encode_increment(IncrementCoordinates coordinates, const Pose& pose,
                                               const Pose& next);

/// The network's raw output target for the transition: the next pose (paper) or the increment.
[[nodiscard]] Eigen::Vector3d output_target(ModelForm form, IncrementCoordinates coordinates,
                                            const Pose& pose, const Pose& next);

/// The next pose from the raw output o: o itself (paper) or pose (+) o. When given,
/// `d_next_d_pose` and `d_next_d_output` (3 x 3) receive the Jacobians.
[[nodiscard]] Pose next_pose(ModelForm form, IncrementCoordinates coordinates, const Pose& pose,
                             const Eigen::Vector3d& output,
                             Eigen::Matrix3d* d_next_d_pose = nullptr,
                             Eigen::Matrix3d* d_next_d_output = nullptr) noexcept;

}  // namespace anpc::ident
