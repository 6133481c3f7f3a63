#include "anpc/nn/elman_sequence.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "anpc/nn/activation.hpp"

namespace anpc::nn {

void SequenceSettings::validate(const ElmanTopology& topology) const {
  std::vector<bool> fed_back(static_cast<std::size_t>(topology.inputs), false);
  for (std::size_t n = 0; n < feedback.size(); ++n) {
    const OutputFeedback& f = feedback[n];
    const std::string where = "SequenceSettings: feedback[" + std::to_string(n) + "]";
    if (f.input < 0 || f.input >= topology.inputs) {
      throw std::invalid_argument(where + ".input = " + std::to_string(f.input) +
                                  ", expected an input slot in [0, " +
                                  std::to_string(topology.inputs) + ")");
    }
    if (f.output < 0 || f.output >= topology.outputs) {
      throw std::invalid_argument(where + ".output = " + std::to_string(f.output) +
                                  ", expected an output in [0, " +
                                  std::to_string(topology.outputs) + ")");
    }
    if (!std::isfinite(f.scale) || !std::isfinite(f.offset)) {
      throw std::invalid_argument(where + ": scale and offset must be finite");
    }
    if (fed_back[static_cast<std::size_t>(f.input)]) {
      throw std::invalid_argument(where + ": input slot " + std::to_string(f.input) +
                                  " is fed back twice");
    }
    fed_back[static_cast<std::size_t>(f.input)] = true;
  }
  if (output_weights.size() != 0) {
    if (output_weights.size() != topology.outputs) {
      throw std::invalid_argument(
          "SequenceSettings: output_weights has " + std::to_string(output_weights.size()) +
          " entries, expected none or outputs = " + std::to_string(topology.outputs));
    }
    if (!output_weights.allFinite() || (output_weights.array() < 0.0).any()) {
      throw std::invalid_argument("SequenceSettings: output_weights must be finite and >= 0");
    }
  }
}

ElmanSequence::ElmanSequence(const ElmanTopology& topology, SequenceSettings settings,
                             Eigen::Index max_steps)
    : topology_(topology), settings_(std::move(settings)), max_steps_(max_steps) {
  topology_.validate();
  settings_.validate(topology_);
  if (max_steps_ < 1) {
    throw std::invalid_argument("ElmanSequence: max_steps = " + std::to_string(max_steps_) +
                                ", expected at least 1");
  }
  const Eigen::Index ni = topology_.inputs, nh = topology_.hidden, no = topology_.outputs;
  output_weights_ =
      settings_.output_weights.size() == 0 ? Eigen::VectorXd::Ones(no) : settings_.output_weights;
  inputs_ = Eigen::MatrixXd::Zero(ni, max_steps_);
  contexts_ = Eigen::MatrixXd::Zero(nh, max_steps_ + 1);
  hidden_ = Eigen::MatrixXd::Zero(nh, max_steps_);
  outputs_ = Eigen::MatrixXd::Zero(no, max_steps_);
  d_outputs_ = Eigen::MatrixXd::Zero(no, max_steps_);
  deltas_ = Eigen::MatrixXd::Zero(nh, max_steps_);
  d_context_ = Eigen::VectorXd::Zero(nh);
  d_input_ = Eigen::VectorXd::Zero(ni);
}

bool ElmanSequence::sizes_fit(const ElmanNetwork& network,
                              const Eigen::Ref<const Eigen::MatrixXd>& inputs,
                              const Eigen::Ref<const Eigen::MatrixXd>& targets,
                              const Eigen::Ref<const Eigen::VectorXd>& initial_context) const {
  return network.topology() == topology_ && inputs.rows() == topology_.inputs &&
         targets.rows() == topology_.outputs && inputs.cols() == targets.cols() &&
         inputs.cols() >= 1 && inputs.cols() <= max_steps_ &&
         initial_context.size() == topology_.hidden;
}

// The network run over the sequence, with the fed-back slots filled in; stores everything the
// backward pass needs and dloss/dO(k) of the loss terms.
double ElmanSequence::forward(const ElmanNetwork& network,
                              const Eigen::Ref<const Eigen::MatrixXd>& inputs,
                              const Eigen::Ref<const Eigen::MatrixXd>& targets,
                              const Eigen::Ref<const Eigen::VectorXd>& initial_context) {
  steps_ = inputs.cols();
  contexts_.col(0) = initial_context;
  double loss = 0.0;
  for (Eigen::Index k = 0; k < steps_; ++k) {
    inputs_.col(k) = inputs.col(k);
    if (k > 0) {
      for (const OutputFeedback& f : settings_.feedback) {
        inputs_(f.input, k) = f.scale * outputs_(f.output, k - 1) + f.offset;
      }
    }
    network.forward_step(inputs_.col(k), contexts_.col(k), hidden_.col(k), outputs_.col(k));
    network.update_context(contexts_.col(k), hidden_.col(k), contexts_.col(k + 1));
    d_outputs_.col(k) = output_weights_.cwiseProduct(outputs_.col(k) - targets.col(k));
    loss += 0.5 * d_outputs_.col(k).dot(outputs_.col(k) - targets.col(k));
  }
  return loss;
}

SequenceResult ElmanSequence::loss(
    const ElmanNetwork& network, const Eigen::Ref<const Eigen::MatrixXd>& inputs,
    const Eigen::Ref<const Eigen::MatrixXd>& targets,
    const Eigen::Ref<const Eigen::VectorXd>& initial_context) noexcept {
  if (!sizes_fit(network, inputs, targets, initial_context)) return {0.0, Status::InvalidInput};
  const double value = forward(network, inputs, targets, initial_context);
  return {value, std::isfinite(value) ? Status::Ok : Status::NonFinite};
}

SequenceResult ElmanSequence::loss_and_gradient(
    const ElmanNetwork& network, const Eigen::Ref<const Eigen::MatrixXd>& inputs,
    const Eigen::Ref<const Eigen::MatrixXd>& targets,
    const Eigen::Ref<const Eigen::VectorXd>& initial_context,
    Eigen::Ref<Eigen::VectorXd> gradient) noexcept {
  if (!sizes_fit(network, inputs, targets, initial_context) ||
      gradient.size() != network.parameter_count()) {
    return {0.0, Status::InvalidInput};
  }
  const double value = forward(network, inputs, targets, initial_context);
  if (!std::isfinite(value)) {
    gradient.setZero();
    return {value, Status::NonFinite};
  }

  // Backward through time. When step k is reached, dloss/dO(k) already holds what step k+1
  // received through the fed-back slots, and d_context_ is dloss/dctx(k+1).
  const auto vh = network.VH();
  const auto vc = network.VC();
  const auto w = network.W();
  const auto& alpha = network.alpha();
  const auto& beta = network.beta();
  const bool direct = network.topology().direct_input_output;
  d_context_.setZero();
  for (Eigen::Index k = steps_ - 1; k >= 0; --k) {
    auto delta = deltas_.col(k);
    delta.noalias() = w.transpose() * d_outputs_.col(k);
    delta += beta.cwiseProduct(d_context_);
    delta.array() *= bipolar_sigmoid_derivative_from_output(hidden_.col(k).array());
    d_context_ = alpha.cwiseProduct(d_context_);
    d_context_.noalias() += vc.transpose() * delta;
    if (k > 0 && !settings_.feedback.empty()) {
      d_input_.noalias() = vh.transpose() * delta;
      if (direct) d_input_.noalias() += network.D().transpose() * d_outputs_.col(k);
      for (const OutputFeedback& f : settings_.feedback) {
        d_outputs_(f.output, k - 1) += f.scale * d_input_[f.input];
      }
    }
  }

  // Weight gradients, summed over the steps as matrix products.
  const ElmanLayout& layout = network.layout();
  double* g = gradient.data();
  const auto deltas = deltas_.leftCols(steps_);
  const auto d_outputs = d_outputs_.leftCols(steps_);
  layout.VH(g).noalias() = deltas * inputs_.leftCols(steps_).transpose();
  layout.VC(g).noalias() = deltas * contexts_.leftCols(steps_).transpose();
  layout.Vb(g) = deltas.rowwise().sum();
  layout.W(g).noalias() = d_outputs * hidden_.leftCols(steps_).transpose();
  layout.Wb(g) = d_outputs.rowwise().sum();
  if (direct) layout.D(g).noalias() = d_outputs * inputs_.leftCols(steps_).transpose();
  return {value, Status::Ok};
}

}  // namespace anpc::nn
