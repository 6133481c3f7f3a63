#include "anpc/nn/mlp.hpp"

#include <stdexcept>
#include <string>

#include "anpc/nn/activation.hpp"
#include "detail.hpp"

namespace anpc::nn {

namespace {
const MlpTopology& validated(const MlpTopology& topology) {
  topology.validate();
  return topology;
}
}  // namespace

void MlpTopology::validate() const {
  if (inputs <= 0 || hidden <= 0 || outputs <= 0) {
    throw std::invalid_argument("MlpTopology: inputs, hidden and outputs must be positive, got " +
                                std::to_string(inputs) + "-" + std::to_string(hidden) + "-" +
                                std::to_string(outputs));
  }
}

MlpLayout::MlpLayout(const MlpTopology& t)
    : inputs(t.inputs), hidden(t.hidden), outputs(t.outputs) {
  v = 0;
  vb = v + hidden * inputs;
  w = vb + hidden;
  wb = w + outputs * hidden;
  d = wb + outputs;
  size = d + (t.direct_input_output ? outputs * inputs : 0);
}

Mlp::Mlp(const MlpTopology& topology, std::uint64_t seed)
    : topology_(validated(topology)),
      layout_(topology_),
      parameters_(Eigen::VectorXd::Zero(layout_.size)) {
  detail::SplitMix64 rng(seed);
  detail::fill_glorot_uniform(V(), inputs(), hidden(), rng);
  detail::fill_glorot_uniform(W(), hidden(), outputs(), rng);
}

void Mlp::set_parameters(const Eigen::Ref<const Eigen::VectorXd>& parameters) {
  if (parameters.size() != parameter_count()) {
    throw std::invalid_argument("Mlp::set_parameters: got " + std::to_string(parameters.size()) +
                                " parameters, expected " + std::to_string(parameter_count()));
  }
  parameters_ = parameters;
}

void Mlp::forward(const Eigen::Ref<const Eigen::VectorXd>& input,
                  Eigen::Ref<Eigen::VectorXd> hidden,
                  Eigen::Ref<Eigen::VectorXd> output) const noexcept {
  // Fixed sizes for the paper's 8-11-2 controller.
  if (layout_.inputs == 8 && layout_.hidden == 11 && layout_.outputs == 2) {
    const double* p = data();
    detail::forward_fixed<8, 11, 2>(p + layout_.v, nullptr, p + layout_.vb, p + layout_.w,
                                    p + layout_.wb,
                                    topology_.direct_input_output ? p + layout_.d : nullptr,
                                    input.data(), nullptr, hidden.data(), output.data());
    return;
  }
  // Coefficient-based products: for these small sizes they beat the blocked kernels.
  hidden.noalias() = V().lazyProduct(input) + Vb();
  hidden = bipolar_sigmoid(hidden.array()).matrix();
  if (topology_.direct_input_output) {
    output.noalias() = W().lazyProduct(hidden) + D().lazyProduct(input) + Wb();
  } else {
    output.noalias() = W().lazyProduct(hidden) + Wb();
  }
}

void Mlp::d_output_d_input(const Eigen::Ref<const Eigen::VectorXd>& hidden,
                           Eigen::Ref<Eigen::MatrixXd> jacobian) const noexcept {
  if (topology_.direct_input_output) {
    jacobian = D();
  } else {
    jacobian.setZero();
  }
  detail::add_scaled_product(W(), bipolar_sigmoid_derivative_from_output(hidden.array()).matrix(),
                             V(), jacobian);
}

// delta_j = f'(net_j) sum_k W_kj dL/dO_k;  dL/dx = V^T delta + D^T dL/dO. Unit by unit, so that
// delta needs no storage.
void Mlp::backward(const Eigen::Ref<const Eigen::VectorXd>& input,
                   const Eigen::Ref<const Eigen::VectorXd>& hidden,
                   const Eigen::Ref<const Eigen::VectorXd>& d_loss_d_output,
                   Eigen::Ref<Eigen::VectorXd> d_loss_d_input,
                   Eigen::Ref<Eigen::VectorXd> d_loss_d_parameters) const noexcept {
  eigen_assert(d_loss_d_parameters.size() == parameter_count());
  const auto v = V();
  const auto w = W();
  double* g = d_loss_d_parameters.data();
  if (topology_.direct_input_output) {
    d_loss_d_input.noalias() = D().transpose() * d_loss_d_output;
    layout_.D(g).noalias() += d_loss_d_output * input.transpose();
  } else {
    d_loss_d_input.setZero();
  }
  for (Eigen::Index j = 0; j < hidden.size(); ++j) {
    const double delta =
        bipolar_sigmoid_derivative_from_output(hidden[j]) * w.col(j).dot(d_loss_d_output);
    d_loss_d_input += delta * v.row(j).transpose();
    layout_.V(g).row(j) += delta * input.transpose();
    layout_.Vb(g)[j] += delta;
  }
  layout_.W(g).noalias() += d_loss_d_output * hidden.transpose();
  layout_.Wb(g) += d_loss_d_output;
}

}  // namespace anpc::nn
