#include "anpc/nn/elman.hpp"

#include <stdexcept>
#include <string>

#include "anpc/nn/activation.hpp"
#include "detail.hpp"

namespace anpc::nn {

namespace {

void check_context_gain(const Eigen::VectorXd& gain, Eigen::Index hidden, const char* name) {
  if (gain.size() != hidden) {
    throw std::invalid_argument("ElmanNetwork: " + std::string(name) + " has " +
                                std::to_string(gain.size()) +
                                " entries, expected hidden = " + std::to_string(hidden));
  }
  for (Eigen::Index c = 0; c < gain.size(); ++c) {
    if (!(gain[c] > 0.0 && gain[c] < 1.0)) {  // also rejects NaN
      throw std::invalid_argument("ElmanNetwork: " + std::string(name) + "[" + std::to_string(c) +
                                  "] = " + std::to_string(gain[c]) +
                                  ", expected a value in (0, 1) (eq. 12)");
    }
  }
}

const ElmanTopology& validated(const ElmanTopology& topology) {
  topology.validate();
  return topology;
}

// Separate streams for the weights and each context gain, so that giving alpha and beta
// explicitly does not change the weights drawn from a seed.
constexpr std::uint64_t kAlphaStream = 0xA1FA000000000001ULL;
constexpr std::uint64_t kBetaStream = 0xBE7A000000000002ULL;

Eigen::VectorXd draw_context_gains(Eigen::Index hidden, std::uint64_t seed, std::uint64_t stream) {
  Eigen::VectorXd gain(hidden > 0 ? hidden : 0);  // a bad size is reported by validate()
  detail::SplitMix64 rng(seed ^ stream);
  for (Eigen::Index c = 0; c < gain.size(); ++c) gain[c] = rng.open_unit();
  return gain;
}

}  // namespace

void ElmanTopology::validate() const {
  if (inputs <= 0 || hidden <= 0 || outputs <= 0) {
    throw std::invalid_argument("ElmanTopology: inputs, hidden and outputs must be positive, got " +
                                std::to_string(inputs) + "-" + std::to_string(hidden) + "-" +
                                std::to_string(outputs));
  }
}

ElmanLayout::ElmanLayout(const ElmanTopology& t)
    : inputs(t.inputs), hidden(t.hidden), outputs(t.outputs) {
  vh = 0;
  vc = vh + hidden * inputs;
  vb = vc + hidden * hidden;
  w = vb + hidden;
  wb = w + outputs * hidden;
  d = wb + outputs;
  size = d + (t.direct_input_output ? outputs * inputs : 0);
}

ElmanNetwork::ElmanNetwork(const ElmanTopology& topology, std::uint64_t seed)
    : ElmanNetwork(topology, draw_context_gains(topology.hidden, seed, kAlphaStream),
                   draw_context_gains(topology.hidden, seed, kBetaStream), seed) {}

ElmanNetwork::ElmanNetwork(const ElmanTopology& topology, const Eigen::VectorXd& alpha,
                           const Eigen::VectorXd& beta, std::uint64_t seed)
    : topology_(validated(topology)),
      layout_(topology_),
      parameters_(Eigen::VectorXd::Zero(layout_.size)) {
  set_context_gains(alpha, beta);
  detail::SplitMix64 rng(seed);
  // The first layer sees the inputs and the context together.
  detail::fill_glorot_uniform(VH(), inputs() + hidden(), hidden(), rng);
  detail::fill_glorot_uniform(VC(), inputs() + hidden(), hidden(), rng);
  detail::fill_glorot_uniform(W(), hidden(), outputs(), rng);
  // Biases and D start at zero: with D enabled the network starts as the paper's form.
}

void ElmanNetwork::set_parameters(const Eigen::Ref<const Eigen::VectorXd>& parameters) {
  if (parameters.size() != parameter_count()) {
    throw std::invalid_argument("ElmanNetwork::set_parameters: got " +
                                std::to_string(parameters.size()) + " parameters, expected " +
                                std::to_string(parameter_count()));
  }
  parameters_ = parameters;
}

void ElmanNetwork::set_context_gains(const Eigen::VectorXd& alpha, const Eigen::VectorXd& beta) {
  check_context_gain(alpha, hidden(), "alpha");
  check_context_gain(beta, hidden(), "beta");
  alpha_ = alpha;
  beta_ = beta;
}

ElmanState ElmanNetwork::make_state() const {
  return {Eigen::VectorXd::Zero(hidden()), Eigen::VectorXd::Zero(hidden())};
}

// Eqs. 65, 67, 11.
void ElmanNetwork::forward_step(const Eigen::Ref<const Eigen::VectorXd>& input,
                                const Eigen::Ref<const Eigen::VectorXd>& context,
                                Eigen::Ref<Eigen::VectorXd> hidden,
                                Eigen::Ref<Eigen::VectorXd> output) const noexcept {
  const bool direct = topology_.direct_input_output;
  // Fixed sizes for the default 7-6-3 network and the paper's 5-6-3.
  if (layout_.hidden == 6 && layout_.outputs == 3 && (layout_.inputs == 7 || layout_.inputs == 5)) {
    const double* p = data();
    (layout_.inputs == 7
         ? detail::forward_fixed<7, 6, 3>
         : detail::forward_fixed<5, 6, 3>)(p + layout_.vh, p + layout_.vc, p + layout_.vb,
                                           p + layout_.w, p + layout_.wb,
                                           direct ? p + layout_.d : nullptr, input.data(),
                                           context.data(), hidden.data(), output.data());
    return;
  }
  // Coefficient-based products: for these small sizes they beat the blocked kernels.
  hidden.noalias() = VH().lazyProduct(input) + VC().lazyProduct(context) + Vb();
  hidden = bipolar_sigmoid(hidden.array()).matrix();
  if (direct) {
    output.noalias() = W().lazyProduct(hidden) + D().lazyProduct(input) + Wb();
  } else {
    output.noalias() = W().lazyProduct(hidden) + Wb();
  }
}

// Eq. 12.
void ElmanNetwork::update_context(const Eigen::Ref<const Eigen::VectorXd>& context,
                                  const Eigen::Ref<const Eigen::VectorXd>& hidden,
                                  Eigen::Ref<Eigen::VectorXd> next_context) const noexcept {
  next_context = alpha_.cwiseProduct(context) + beta_.cwiseProduct(hidden);
}

void ElmanNetwork::step(ElmanState& state, const Eigen::Ref<const Eigen::VectorXd>& input,
                        Eigen::Ref<Eigen::VectorXd> output) const noexcept {
  forward_step(input, state.context, state.hidden, output);
  update_context(state.context, state.hidden, state.context);
}

void ElmanNetwork::d_output_d_input(const Eigen::Ref<const Eigen::VectorXd>& hidden,
                                    Eigen::Ref<Eigen::MatrixXd> jacobian) const noexcept {
  if (topology_.direct_input_output) {
    jacobian = D();
  } else {
    jacobian.setZero();
  }
  detail::add_scaled_product(W(), bipolar_sigmoid_derivative_from_output(hidden.array()).matrix(),
                             VH(), jacobian);
}

ElmanStepJacobians ElmanNetwork::make_step_jacobians() const {
  return {Eigen::MatrixXd::Zero(outputs(), inputs()), Eigen::MatrixXd::Zero(outputs(), hidden()),
          Eigen::MatrixXd::Zero(hidden(), inputs()), Eigen::MatrixXd::Zero(hidden(), hidden())};
}

void ElmanNetwork::step_jacobians(const Eigen::Ref<const Eigen::VectorXd>& hidden,
                                  ElmanStepJacobians& jacobians) const noexcept {
  const auto slope = bipolar_sigmoid_derivative_from_output(hidden.array()).matrix();
  d_output_d_input(hidden, jacobians.d_output_d_input);
  jacobians.d_output_d_context.setZero();
  detail::add_scaled_product(W(), slope, VC(), jacobians.d_output_d_context);
  const auto beta_slope = beta_.cwiseProduct(slope);
  jacobians.d_next_context_d_input.noalias() = beta_slope.asDiagonal() * VH();
  jacobians.d_next_context_d_context.noalias() = beta_slope.asDiagonal() * VC();
  jacobians.d_next_context_d_context.diagonal() += alpha_;
}

void ElmanNetwork::backward_step(const Eigen::Ref<const Eigen::VectorXd>& input,
                                 const Eigen::Ref<const Eigen::VectorXd>& context,
                                 const Eigen::Ref<const Eigen::VectorXd>& hidden,
                                 const Eigen::Ref<const Eigen::VectorXd>& d_loss_d_output,
                                 const Eigen::Ref<const Eigen::VectorXd>& d_loss_d_next_context,
                                 Eigen::Ref<Eigen::VectorXd> d_loss_d_input,
                                 Eigen::Ref<Eigen::VectorXd> d_loss_d_context) const noexcept {
  backward_step_impl(input, context, hidden, d_loss_d_output, d_loss_d_next_context, d_loss_d_input,
                     d_loss_d_context, nullptr);
}

void ElmanNetwork::backward_step(const Eigen::Ref<const Eigen::VectorXd>& input,
                                 const Eigen::Ref<const Eigen::VectorXd>& context,
                                 const Eigen::Ref<const Eigen::VectorXd>& hidden,
                                 const Eigen::Ref<const Eigen::VectorXd>& d_loss_d_output,
                                 const Eigen::Ref<const Eigen::VectorXd>& d_loss_d_next_context,
                                 Eigen::Ref<Eigen::VectorXd> d_loss_d_input,
                                 Eigen::Ref<Eigen::VectorXd> d_loss_d_context,
                                 Eigen::Ref<Eigen::VectorXd> d_loss_d_parameters) const noexcept {
  backward_step_impl(input, context, hidden, d_loss_d_output, d_loss_d_next_context, d_loss_d_input,
                     d_loss_d_context, d_loss_d_parameters.data());
}

// The chain rule of eqs. 14-22, with the context's own path (eq. 12) added:
//   delta_j = f'(net_j) (sum_k W_kj dL/dO_k + beta_j dL/dctx_j(k+1))     (dL/dnet_j)
//   dL/dG   = VH^T delta + D^T dL/dO,   dL/dctx(k) = alpha .* dL/dctx(k+1) + VC^T delta
// Unit by unit, so that delta needs no storage.
void ElmanNetwork::backward_step_impl(
    const Eigen::Ref<const Eigen::VectorXd>& input,
    const Eigen::Ref<const Eigen::VectorXd>& context,
    const Eigen::Ref<const Eigen::VectorXd>& hidden,
    const Eigen::Ref<const Eigen::VectorXd>& d_loss_d_output,
    const Eigen::Ref<const Eigen::VectorXd>& d_loss_d_next_context,
    Eigen::Ref<Eigen::VectorXd> d_loss_d_input, Eigen::Ref<Eigen::VectorXd> d_loss_d_context,
    double* d_loss_d_parameters) const noexcept {
  eigen_assert(d_loss_d_input.size() == inputs() && d_loss_d_context.size() == hidden());
  const auto vh = VH();
  const auto vc = VC();
  const auto w = W();
  if (topology_.direct_input_output) {
    d_loss_d_input.noalias() = D().transpose() * d_loss_d_output;
  } else {
    d_loss_d_input.setZero();
  }
  d_loss_d_context = alpha_.cwiseProduct(d_loss_d_next_context);
  for (Eigen::Index j = 0; j < hidden.size(); ++j) {
    const double delta = bipolar_sigmoid_derivative_from_output(hidden[j]) *
                         (w.col(j).dot(d_loss_d_output) + beta_[j] * d_loss_d_next_context[j]);
    d_loss_d_input += delta * vh.row(j).transpose();
    d_loss_d_context += delta * vc.row(j).transpose();
    if (d_loss_d_parameters != nullptr) {
      layout_.VH(d_loss_d_parameters).row(j) += delta * input.transpose();
      layout_.VC(d_loss_d_parameters).row(j) += delta * context.transpose();
      layout_.Vb(d_loss_d_parameters)[j] += delta;
    }
  }
  if (d_loss_d_parameters != nullptr) {
    layout_.W(d_loss_d_parameters).noalias() += d_loss_d_output * hidden.transpose();
    layout_.Wb(d_loss_d_parameters) += d_loss_d_output;
    if (topology_.direct_input_output) {
      layout_.D(d_loss_d_parameters).noalias() += d_loss_d_output * input.transpose();
    }
  }
}

}  // namespace anpc::nn
