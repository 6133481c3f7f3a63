#pragma once
// Offline training of the feedforward neural controller of section III.B (eqs. 23-33,
// control/neural_feedforward.hpp) through the posture identifier (fig. 6). Not real-time. It
// sits above both: the controller's inference knows nothing of it, and it runs the identifier.
//
// train_feedforward runs each training reference through the identifier with the robot
// presumed on it (series-parallel: the pose and the last increment are the reference's, the
// torques and the context are the rollout's own) and minimises eq. 23 on the robot-frame error
// of eq. 27 between q_r(k+1) and the identifier's prediction q_m(k+1) for the MLP's torques.
// The gradient goes back through the identifier's step Jacobians (eqs. 28-29,
// d q_m(k+1) / d tau) into the MLP (eqs. 24-33), and through the carried state (the previous
// torques and the context) to the earlier samples: back-propagation through time. The loop
// (Adam, the learning-rate decay, the best-validation weights) is training/training.hpp's.
// docs/feedforward.md measures the choices.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "anpc/control/neural_feedforward.hpp"
#include "anpc/core/types.hpp"
#include "anpc/ident/identifier.hpp"

namespace anpc::learning {

/// The random reference motions of the training set: lemniscates, circles and lines of random
/// size, centre, direction and speed inside the working region of the identification data
/// (ident::ExcitationSettings), sampled at Ts, each with one sample before its start (the
/// presumed previous pose).
struct FeedforwardTrainingSettings {
  control::FeedforwardInputs inputs = control::FeedforwardInputs::Increment;
  Eigen::Index hidden = 11;
  bool direct_input_output = false;  ///< the MLP's linear connection D
  int references = 40;               ///< training motions (as many again for validation)
  int samples_per_reference = 60;    ///< samples of each (plus the one before its start)
  double min_speed_mps = 0.02, max_speed_mps = 0.3;  ///< peak speed of each motion
  double max_turn_rate_radps = 0.8;
  double theta_weight = 1.0;      ///< weight of e_theta^2 in eq. 23 [m^2/rad^2]
  double torque_rate_weight = 0;  ///< optional 1/2 w |tau(k) - tau(k-1)|^2 [m^2/(N m)^2]
  double torque_scale_Nm = 0.05;  ///< output scale and scale of the tau(k-1) inputs
  int epochs = 400;               ///< full-batch Adam steps
  double learning_rate = 1e-2, final_learning_rate = 1e-3;  ///< geometric decay
  double gradient_clip = 10.0;
  int validation_every = 10;  ///< the best-validation weights are kept
  std::uint64_t seed = 1;     ///< references and initial weights
  void validate() const;      ///< throws std::invalid_argument naming the setting
};

/// A set of reference motions: references[m][i] = q_r(t_0 + (i - 1) Ts), i = 0 .. samples + 2;
/// the loss counts samples 1 .. samples.
struct FeedforwardTrainingData {
  std::vector<std::vector<Pose>> references;
};

/// The training (or, with another seed, validation) motions of `settings`.
[[nodiscard]] FeedforwardTrainingData generate_feedforward_references(
    const FeedforwardTrainingSettings& settings, double sample_time_s, std::uint64_t seed);

/// The input and output scaling for `data`.
[[nodiscard]] control::FeedforwardScaling feedforward_scaling(const FeedforwardTrainingData& data,
                                                              control::FeedforwardInputs inputs,
                                                              double torque_scale_Nm);

/// The training loss (eq. 23 with eq. 27, mean over all samples, plus the optional torque-rate
/// term) of `model` on `data` through `identifier`; with `d_loss_d_parameters`
/// [parameter_count], its exact gradient by back-propagation through the identifier and time.
[[nodiscard]] double feedforward_loss(const ident::PostureIdentifier& identifier,
                                      const control::FeedforwardModel& model,
                                      const FeedforwardTrainingData& data,
                                      const FeedforwardTrainingSettings& settings,
                                      Eigen::VectorXd* d_loss_d_parameters = nullptr);

struct FeedforwardTrainingProgress {
  int epoch = 0, epochs = 0;
  double training_loss = 0.0;
  double validation_loss = 0.0;  ///< latest check
};
using FeedforwardProgressCallback = std::function<void(const FeedforwardTrainingProgress&)>;

struct FeedforwardTrainingResult {
  control::FeedforwardModel model;
  double initial_loss = 0.0, final_loss = 0.0;                  ///< training set
  double initial_validation_loss = 0.0, validation_loss = 0.0;  ///< of the kept weights
  int epochs = 0;
  double seconds = 0.0;
};

/// Trains the feedforward controller through a trained identifier (fig. 6). Seeded and
/// deterministic; `progress` is called at every validation check. Throws std::invalid_argument
/// on bad settings.
[[nodiscard]] FeedforwardTrainingResult train_feedforward(
    const ident::PostureIdentifier& identifier, const FeedforwardTrainingSettings& settings = {},
    const FeedforwardProgressCallback& progress = {});

}  // namespace anpc::learning
