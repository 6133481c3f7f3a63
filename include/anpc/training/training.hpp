#pragma once
// The pieces of offline training that the identifier's (ident/training.hpp) and the feedforward
// controller's (learning/feedforward_training.hpp) share: gradient clipping, a first-order
// optimiser (the paper's gradient descent, eqs. 14-22 over a whole set, or Adam), a geometric
// learning-rate schedule, early stopping on a validation set that keeps the best weights, the
// seed of a validation set, and the loop that joins them. They know nothing of networks: the
// parameters are a flat vector, the losses functions of it. Not real-time: it allocates and
// calls back; the library does no I/O, so progress goes through a callback.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>

namespace anpc::training {

/// Scales `gradient` down to norm `clip` when its norm is larger.
void clip_gradient(Eigen::Ref<Eigen::VectorXd> gradient, double clip) noexcept;

enum class Method { GradientDescent, Adam };

/// One update of the parameters per call: gradient descent (parameters -= rate gradient), or
/// Adam (Kingma and Ba, 2015) with beta1 0.9, beta2 0.999, epsilon 1e-12 and bias-corrected
/// moments.
class Optimiser {
 public:
  Optimiser(Method method, Eigen::Index parameters);
  /// Throws std::invalid_argument when the sizes differ from the constructor's.
  void step(Eigen::Ref<Eigen::VectorXd> parameters, const Eigen::VectorXd& gradient, double rate);
  /// Updates made so far.
  [[nodiscard]] long steps() const { return steps_; }

 private:
  Method method_;
  Eigen::VectorXd m_, v_;  // Adam's first and second moments
  long steps_ = 0;
};

/// The learning rate decaying geometrically from `initial` at the first epoch to `final` at
/// the last (`initial` throughout with a single epoch). Two ways to compute it, which differ in
/// the last bits: Power gives epoch e of n as initial (final / initial)^(e / (n - 1)); Product
/// multiplies the previous epoch's rate by (final / initial)^(1 / (n - 1)). The identifier's
/// training uses Power and the feedforward's Product, the arithmetic their results were
/// measured with.
struct GeometricSchedule {
  enum class Arithmetic { Power, Product };
  double initial = 1e-3;
  double final = 1e-3;
  Arithmetic arithmetic = Arithmetic::Power;
  /// The rate of epoch `epoch` (from 0) of `epochs`.
  [[nodiscard]] double rate(int epoch, int epochs) const;
};

/// Whether epoch `epoch` (from 1) of `epochs` ends with a validation check: every `every`
/// epochs and at the last.
[[nodiscard]] bool validation_due(int epoch, int epochs, int every) noexcept;

/// Early stopping on a validation set: keeps the parameters of the lowest finite validation loss
/// seen (the starting ones until a check beats them), and says when `patience` checks in a row
/// have not lowered it (never with patience 0).
class EarlyStopping {
 public:
  EarlyStopping(const Eigen::VectorXd& parameters, double validation_loss, int patience = 0);
  /// Records the validation loss of `parameters`; returns whether training should stop.
  bool check(const Eigen::Ref<const Eigen::VectorXd>& parameters, double validation_loss);
  [[nodiscard]] const Eigen::VectorXd& best_parameters() const { return best_; }
  [[nodiscard]] double best_loss() const { return best_loss_; }

 private:
  Eigen::VectorXd best_;
  double best_loss_;
  int patience_;
  int checks_without_progress_ = 0;
};

/// The seed of the validation set that goes with a training set drawn from `training_seed`:
/// the seed with the bits of `stream` flipped. Each kind of data set has its own stream, so
/// that one seed gives independent training and validation draws.
[[nodiscard]] constexpr std::uint64_t validation_seed(std::uint64_t training_seed,
                                                      std::uint64_t stream) {
  return training_seed ^ stream;
}

/// Full-batch first-order training with early stopping.
struct DescentSettings {
  Method method = Method::Adam;
  int epochs = 0;  ///< updates at most
  GeometricSchedule learning_rate;
  double gradient_clip = 10.0;  ///< the gradient's norm is clipped to this
  int validation_every = 1;     ///< epochs between validation checks (and one at the last)
  int patience = 0;             ///< see EarlyStopping
};

struct DescentProgress {
  int epoch = 0, epochs = 0;
  double training_loss = 0.0;    ///< before this epoch's update
  double validation_loss = 0.0;  ///< after it
};
using DescentProgressCallback = std::function<void(const DescentProgress&)>;

struct DescentResult {
  int epochs = 0;  ///< updates made: fewer than asked after a non-finite loss or on patience
  double first_loss = std::numeric_limits<double>::quiet_NaN();  ///< before the first update
  double final_loss = 0.0;               ///< the training loss of the kept parameters
  double initial_validation_loss = 0.0;  ///< of the starting parameters
  double best_validation_loss = 0.0;     ///< of the kept parameters
};

/// The training loss of the present parameters, and with `gradient` its gradient
/// [parameters]; and the validation loss of the present parameters.
using TrainingLoss = std::function<double(Eigen::VectorXd* gradient)>;
using ValidationLoss = std::function<double()>;

/// Trains `parameters` (a view of the weights the two losses evaluate): per epoch the training
/// loss and its gradient, clipped, one optimiser step at the schedule's rate, and at the
/// validation checks early stopping (`progress` is called at each). Stops at a non-finite loss
/// or gradient, before its update. Ends with the best parameters. Throws std::invalid_argument
/// on bad settings.
DescentResult descend(Eigen::Ref<Eigen::VectorXd> parameters, const TrainingLoss& training,
                      const ValidationLoss& validation, const DescentSettings& settings,
                      const DescentProgressCallback& progress = {});

}  // namespace anpc::training
