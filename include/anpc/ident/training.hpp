#pragma once
// Offline training of the posture identifier (not real-time): series-parallel first, then
// parallel (section III.A, eq. 13), on scaled data, with gradient clipping, early stopping on the
// validation set, and either the paper's plain gradient descent (learning rate 0.1) or Adam with
// full back-propagation through time, or Levenberg-Marquardt. The optimisers, the learning-rate
// schedule and the early stopping are training/training.hpp's. Seeded and deterministic. The
// library does no I/O: the caller sees the progress through a callback.

#include <cstdint>
#include <functional>
#include <optional>

#include "anpc/ident/data.hpp"
#include "anpc/ident/model.hpp"
#include "anpc/ident/rollout.hpp"
#include "anpc/ident/torque_history.hpp"

namespace anpc::ident {

/// GradientDescent: the paper's (eqs. 14-22 over the whole set, one update per epoch);
/// Adam: with full back-propagation through time; LevenbergMarquardt: Gauss-Newton on the
/// residuals with their exact Jacobian by forward sensitivities through time (one epoch is one
/// accepted or rejected damped step; the problem has under 200 weights).
enum class Optimizer { GradientDescent, Adam, LevenbergMarquardt };
[[nodiscard]] std::string_view to_string(Optimizer optimizer);

struct PhaseSettings {
  int epochs = 0;                     ///< full passes over the training set (one update each)
  double learning_rate = 1e-3;        ///< initial step (Levenberg-Marquardt: initial damping)
  double final_learning_rate = 1e-3;  ///< the step decays geometrically to this by the last epoch
  int patience = 0;           ///< stop after this many validation checks without progress; 0: never
  int validation_every = 25;  ///< epochs between validation checks
};

struct TrainingSettings {
  ModelForm form = ModelForm::Increment;
  IncrementCoordinates coordinates = IncrementCoordinates::Arc;
  Eigen::Index hidden = 6;
  bool direct_input_output = true;  ///< the linear connection D (increment form default)
  /// H, the previous torques in the increment form's input (model.hpp), 1..kMaxTorqueHistory;
  /// 0: chosen from the data by choose_torque_history (torque_history.hpp).
  int torque_history = 0;
  /// Initialise the output layer (W, Wb and D) by linear least squares on the series-parallel
  /// data: the output layer enters the loss linearly, so this is its exact optimum.
  bool least_squares_initialisation = true;
  Optimizer optimizer = Optimizer::LevenbergMarquardt;
  PhaseSettings series_parallel{20, 1e-3, 1e-3, 0, 5};
  PhaseSettings parallel{10, 1e-3, 1e-3, 0, 5};
  Eigen::Index parallel_window = 125;  ///< the parallel runs start from measured states this often
  double gradient_clip = 10.0;         ///< the gradient's norm is clipped to this
  RolloutSettings rollout;
  std::uint64_t seed = 1;  ///< weights and context gains

  /// Adam with full back-propagation through time (the stronger first-order alternative).
  [[nodiscard]] static TrainingSettings adam();
  /// The paper's schedule: paper form 5-6-6-3, gradient descent at 0.1, 3244 series-parallel
  /// epochs then parallel ones up to epoch 3538, no least-squares start.
  [[nodiscard]] static TrainingSettings paper();
  void validate() const;  ///< throws std::invalid_argument
};

enum class TrainingPhase { SeriesParallel, Parallel };

struct TrainingProgress {
  TrainingPhase phase = TrainingPhase::SeriesParallel;
  int epoch = 0;   ///< within the phase, from 1
  int epochs = 0;  ///< of the phase
  double training_loss = 0.0;
  double validation_loss = 0.0;  ///< latest check (NaN before the first)
};

using ProgressCallback = std::function<void(const TrainingProgress&)>;

struct TrainingResult {
  IdentifierModel model;
  int series_parallel_epochs = 0;  ///< run (fewer than configured on early stopping)
  int parallel_epochs = 0;
  double seconds = 0.0;
  /// What the data said of the torque history, when they chose it (torque_history 0 in the
  /// settings, increment form).
  std::optional<TorqueHistoryChoice> torque_history_choice;
};

/// Trains a model on `training`, early-stopping on `validation`. Throws std::invalid_argument on
/// bad settings or sets. `progress` is called about once per validation check.
[[nodiscard]] TrainingResult train(const IdentificationData& training,
                                   const IdentificationData& validation,
                                   const TrainingSettings& settings,
                                   const ProgressCallback& progress = {});

}  // namespace anpc::ident
