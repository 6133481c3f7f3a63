#pragma once
// Back-propagation through time for the Elman network over a whole sequence (the "dynamic
// back-propagation" of eqs. 13-22, carried through every step instead of truncated at one).
//
// Two configurations (section III.A):
//   series-parallel: every input G(k) is given data (the measured pose);
//   parallel:        some input slots are the network's own previous outputs, fed back through
//                    an affine map  G_i(k) = scale * O_o(k-1) + offset  (so that scaled
//                    coordinates work); at k = 0 those slots take the data.
// The gradient flows back through the context units and through the fed-back outputs.
//
//   loss = 1/2 sum_k sum_o weight_o (O_o(k) - target_o(k))^2        (eq. 13, weighted)
//
// Settings (what is fed back, the output weights), workspace (allocated once for a maximum
// sequence length) and result (loss and status) are kept apart; a training loop calls
// `loss_and_gradient` again and again without allocating.

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "anpc/core/types.hpp"
#include "anpc/nn/elman.hpp"

namespace anpc::nn {

/// Input slot `input` at step k >= 1 is scale * O_output(k-1) + offset instead of the data.
struct OutputFeedback {
  Eigen::Index input = 0;
  Eigen::Index output = 0;
  double scale = 1.0;
  double offset = 0.0;
};

struct SequenceSettings {
  std::vector<OutputFeedback> feedback;  ///< empty: series-parallel; one entry per fed-back slot
  Eigen::VectorXd output_weights;        ///< weight_o >= 0 per output; empty means all 1

  [[nodiscard]] static SequenceSettings series_parallel() { return {}; }
  [[nodiscard]] static SequenceSettings parallel(std::vector<OutputFeedback> feedback) {
    return {std::move(feedback), {}};
  }
  /// Throws std::invalid_argument naming the entry that does not fit `topology`.
  void validate(const ElmanTopology& topology) const;
};

struct SequenceResult {
  double loss = 0.0;
  Status status = Status::Ok;  ///< InvalidInput on wrong sizes, NonFinite on a non-finite loss
};

/// Settings plus the workspace for sequences of up to `max_steps` steps, for networks of one
/// topology.
class ElmanSequence {
 public:
  /// Allocates everything. Throws std::invalid_argument on bad settings or max_steps < 1.
  ElmanSequence(const ElmanTopology& topology, SequenceSettings settings, Eigen::Index max_steps);

  /// Runs the network over the sequence from `initial_context` [hidden]: `inputs` [inputs x T]
  /// is G(0..T-1) (fed-back slots are read only at k = 0), `targets` [outputs x T] the desired
  /// O(0..T-1), T <= max_steps. Returns the loss. Allocation-free.
  SequenceResult loss(const ElmanNetwork& network, const Eigen::Ref<const Eigen::MatrixXd>& inputs,
                      const Eigen::Ref<const Eigen::MatrixXd>& targets,
                      const Eigen::Ref<const Eigen::VectorXd>& initial_context) noexcept;

  /// As `loss`, and writes dloss/dparameters into `gradient` [parameter_count()] (overwritten,
  /// laid out as network.parameters()). Allocation-free.
  SequenceResult loss_and_gradient(const ElmanNetwork& network,
                                   const Eigen::Ref<const Eigen::MatrixXd>& inputs,
                                   const Eigen::Ref<const Eigen::MatrixXd>& targets,
                                   const Eigen::Ref<const Eigen::VectorXd>& initial_context,
                                   Eigen::Ref<Eigen::VectorXd> gradient) noexcept;

  [[nodiscard]] const SequenceSettings& settings() const { return settings_; }
  [[nodiscard]] Eigen::Index max_steps() const { return max_steps_; }
  /// Steps of the last run.
  [[nodiscard]] Eigen::Index steps() const { return steps_; }

  // What the last run computed (views of the workspace, valid until the next run).
  /// G(k) as used, with the fed-back slots filled in [inputs x T].
  [[nodiscard]] auto used_inputs() const { return inputs_.leftCols(steps_); }
  /// ctx(0..T) [hidden x (T+1)].
  [[nodiscard]] auto contexts() const { return contexts_.leftCols(steps_ + 1); }
  /// h(k) [hidden x T].
  [[nodiscard]] auto hidden() const { return hidden_.leftCols(steps_); }
  /// O(k) [outputs x T].
  [[nodiscard]] auto outputs() const { return outputs_.leftCols(steps_); }
  /// dloss/dctx(0) from the last loss_and_gradient [hidden].
  [[nodiscard]] const Eigen::VectorXd& d_loss_d_initial_context() const { return d_context_; }

 private:
  [[nodiscard]] bool sizes_fit(const ElmanNetwork& network,
                               const Eigen::Ref<const Eigen::MatrixXd>& inputs,
                               const Eigen::Ref<const Eigen::MatrixXd>& targets,
                               const Eigen::Ref<const Eigen::VectorXd>& initial_context) const;
  double forward(const ElmanNetwork& network, const Eigen::Ref<const Eigen::MatrixXd>& inputs,
                 const Eigen::Ref<const Eigen::MatrixXd>& targets,
                 const Eigen::Ref<const Eigen::VectorXd>& initial_context);

  ElmanTopology topology_;
  SequenceSettings settings_;
  Eigen::Index max_steps_;
  Eigen::Index steps_ = 0;
  Eigen::VectorXd output_weights_;  // [outputs], settings' weights or ones
  Eigen::MatrixXd inputs_;          // [inputs x max_steps]
  Eigen::MatrixXd contexts_;        // [hidden x (max_steps + 1)]
  Eigen::MatrixXd hidden_;          // [hidden x max_steps]
  Eigen::MatrixXd outputs_;         // [outputs x max_steps]
  Eigen::MatrixXd d_outputs_;       // dloss/dO [outputs x max_steps]
  Eigen::MatrixXd deltas_;          // dloss/dnet [hidden x max_steps]
  Eigen::VectorXd d_context_;       // dloss/dctx(k) [hidden]
  Eigen::VectorXd d_input_;         // dloss/dG(k) [inputs]
};

}  // namespace anpc::nn
