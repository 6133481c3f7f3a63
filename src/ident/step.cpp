#include "anpc/ident/step.hpp"

#include <utility>

#include "anpc/nn/activation.hpp"

namespace anpc::ident {

StateLayout StateLayout::of(ModelForm form, Eigen::Index hidden, int torque_history) {
  StateLayout l;
  l.hidden = hidden;
  if (form == ModelForm::Increment) {
    l.increment = kPose + 3;
    l.previous_torque = l.increment + 3;
    l.torque_history = torque_history;
    l.context = l.previous_torque + 2 * l.torque_history;
    l.fed_back = l.increment;
  } else {
    l.context = kPose + 3;
    l.fed_back = kPose;
  }
  l.size = l.context + hidden;
  return l;
}

StateLayout StateLayout::of(const IdentifierModel& model) {
  return of(model.form, model.network.hidden(), model.torque_history);
}

// Eqs. 66 (or the increment form's G), 65, 67, 11 on the scaled input, then eq. 12, the output
// unscaled and the composition.
Pose step_forward(const IdentifierModel& model, const StepState& state, const Torques& tau,
                  const Eigen::Ref<const Eigen::VectorXd>& context, StepTrace trace,
                  Eigen::Matrix3d* d_next_d_pose, Eigen::Matrix3d* d_next_d_output) noexcept {
  const nn::ElmanNetwork& net = model.network;
  const Scaling& sc = model.scaling;
  raw_input(model.form, tau, state.pose, state.previous_increment, state.previous_taus,
            trace.input);
  trace.input = (trace.input - sc.input_offset).cwiseQuotient(sc.input_scale);
  net.forward_step(trace.input, context, trace.hidden, trace.output);
  net.update_context(context, trace.hidden, trace.next_context);
  trace.raw_output = trace.output.cwiseProduct(sc.output_scale) + sc.output_offset;
  return next_pose(model.form, model.coordinates, state.pose, trace.raw_output, d_next_d_pose,
                   d_next_d_output);
}

IdentifierStep::IdentifierStep(IdentifierModel model) : model_(std::move(model)) {
  model_.validate();
  const nn::ElmanNetwork& net = model_.network;
  const Eigen::Index ni = net.inputs(), nh = net.hidden(), np = net.parameter_count();
  layout_ = StateLayout::of(model_);
  input_ = Eigen::VectorXd::Zero(ni);
  hidden_ = Eigen::VectorXd::Zero(nh);
  output_ = Eigen::VectorXd::Zero(kOutputs);
  next_context_ = Eigen::VectorXd::Zero(nh);
  jacobians_ = net.make_step_jacobians();
  d_output_d_state_ = Eigen::MatrixXd::Zero(kOutputs, layout_.size);
  d_output_d_weights_ = Eigen::MatrixXd::Zero(kOutputs, np);
  slope_ = Eigen::VectorXd::Zero(nh);
  hidden_work_ = Eigen::VectorXd::Zero(nh);
  unit_output_ = Eigen::VectorXd::Zero(kOutputs);
  unit_context_ = Eigen::VectorXd::Zero(nh);
  d_input_ = Eigen::VectorXd::Zero(ni);
  d_context_ = Eigen::VectorXd::Zero(nh);
  weight_row_ = Eigen::VectorXd::Zero(np);
  vh_fed_ = Eigen::MatrixXd::Zero(nh, ni - kFedBackInput);
  vh_tau_ = Eigen::MatrixXd::Zero(nh, 2);
  w_out_ = Eigen::MatrixXd::Zero(kOutputs, nh);
  d_fed_ = Eigen::MatrixXd::Zero(kOutputs, ni - kFedBackInput);
  d_tau_ = Eigen::MatrixXd::Zero(kOutputs, 2);
  refresh();
}

void IdentifierStep::refresh() noexcept {
  const nn::ElmanNetwork& net = model_.network;
  const Scaling& sc = model_.scaling;
  const Eigen::Index fed = net.inputs() - kFedBackInput;
  const auto inverse_input_scale = sc.input_scale.cwiseInverse();
  vh_tau_.noalias() = net.VH().leftCols<2>() * inverse_input_scale.head<2>().asDiagonal();
  vh_fed_.noalias() = net.VH().rightCols(fed) * inverse_input_scale.tail(fed).asDiagonal();
  w_out_.noalias() = sc.output_scale.asDiagonal() * net.W();
  if (net.topology().direct_input_output) {
    d_tau_.noalias() = sc.output_scale.asDiagonal() * net.D().leftCols<2>() *
                       inverse_input_scale.head<2>().asDiagonal();
    d_fed_.noalias() = sc.output_scale.asDiagonal() * net.D().rightCols(fed) *
                       inverse_input_scale.tail(fed).asDiagonal();
  }
}

Pose IdentifierStep::forward(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                             Eigen::Matrix3d* d_next_d_pose,
                             Eigen::Matrix3d* d_next_d_output) const noexcept {
  StepState state;
  state.pose = z.segment<3>(StateLayout::kPose);
  if (layout_.has_increment()) {
    state.previous_increment = z.segment<3>(layout_.increment);
    state.previous_taus = z.segment(layout_.previous_torque, 2 * layout_.torque_history);
  }
  return step_forward(model_, state, tau, z.segment(layout_.context, layout_.hidden),
                      StepTrace{input_, hidden_, output_, raw_output_, next_context_},
                      d_next_d_pose, d_next_d_output);
}

void IdentifierStep::write_next(const Eigen::Ref<const Eigen::VectorXd>& z, const Pose& next,
                                const Torques& tau,
                                Eigen::Ref<Eigen::VectorXd> z_next) const noexcept {
  if (layout_.has_increment()) {
    // tau(k-h) -> tau(k-h-1), from the oldest, so that z_next may be z.
    const Eigen::Index first = layout_.previous_torque;
    for (Eigen::Index i = 2 * layout_.torque_history - 1; i >= 2; --i) {
      z_next[first + i] = z[first + i - 2];
    }
    z_next.segment<2>(first) = tau;
    z_next.segment<3>(layout_.increment) = raw_output_;
  }
  z_next.segment<3>(StateLayout::kPose) = next;
  z_next.segment(layout_.context, layout_.hidden) = next_context_;
}

void IdentifierStep::step(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                          Eigen::Ref<Eigen::VectorXd> z_next,
                          const StepJacobians& jacobians) const noexcept {
  Eigen::Matrix3d d_next_d_pose, d_next_d_output;
  const bool any = jacobians.d_next_d_state || jacobians.d_next_d_tau || jacobians.d_next_d_weights;
  const Pose next =
      forward(z, tau, any ? &d_next_d_pose : nullptr, any ? &d_next_d_output : nullptr);
  if (jacobians.d_next_d_state) {
    state_jacobian(d_next_d_pose, d_next_d_output, *jacobians.d_next_d_state);
  }
  if (jacobians.d_next_d_tau) {
    slope_ = nn::bipolar_sigmoid_derivative_from_output(hidden_.array()).matrix();
    torque_jacobian(d_next_d_output, *jacobians.d_next_d_tau);
  }
  if (jacobians.d_next_d_weights) weight_jacobian(z, d_next_d_output, *jacobians.d_next_d_weights);
  write_next(z, next, tau, z_next);  // last, so that z_next may be z
}

// dF/dz from the network's step Jacobians in scaled units (at the hidden outputs forward() left),
// chained with the scaling of the fed-back inputs and of the outputs, and with the composition.
void IdentifierStep::state_jacobian(const Eigen::Matrix3d& d_next_d_pose,
                                    const Eigen::Matrix3d& d_next_d_output,
                                    Eigen::MatrixXd& jx) const noexcept {
  const nn::ElmanNetwork& net = model_.network;
  const Scaling& sc = model_.scaling;
  const Eigen::Index nh = layout_.hidden, co = layout_.context;
  net.step_jacobians(hidden_, jacobians_);
  const auto& j = jacobians_;
  jx.setZero();
  d_output_d_state_.setZero();
  for (Eigen::Index i = kFedBackInput; i < net.inputs(); ++i) {
    const Eigen::Index col = layout_.fed_back + (i - kFedBackInput);
    d_output_d_state_.col(col) =
        sc.output_scale.cwiseProduct(j.d_output_d_input.col(i)) / sc.input_scale[i];
    jx.block(co, col, nh, 1) = j.d_next_context_d_input.col(i) / sc.input_scale[i];
  }
  d_output_d_state_.middleCols(co, nh).noalias() =
      sc.output_scale.asDiagonal() * j.d_output_d_context;
  jx.block(co, co, nh, nh) = j.d_next_context_d_context;
  jx.middleRows<3>(StateLayout::kPose).noalias() = d_next_d_output * d_output_d_state_;
  jx.block<3, 3>(StateLayout::kPose, StateLayout::kPose) += d_next_d_pose;
  if (layout_.has_increment()) {
    jx.middleRows<3>(layout_.increment) = d_output_d_state_;
    for (Eigen::Index h = 1; h < layout_.torque_history; ++h) {
      const Eigen::Index row = layout_.previous_torque + 2 * h;
      jx.block<2, 2>(row, row - 2).setIdentity();  // tau(k-h) is the next state's tau(k-h-1)
    }
  }
}

// dF/dtau through the layers in raw units, at the point forward() left (slope_ current):
//   dh = f'(net) .* VH_tau,  do = W dh + D_tau,  d ctx' = beta .* dh,  d pose' = dpose'/do do,
// and in the increment form o(k) and tau(k) stored in z_next.
void IdentifierStep::torque_jacobian(const Eigen::Matrix3d& d_next_d_output,
                                     Eigen::MatrixXd& ju) const noexcept {
  auto d_next_context = ju.middleRows(layout_.context, layout_.hidden);
  d_next_context = slope_.asDiagonal() * vh_tau_;  // dh
  const Eigen::Matrix<double, 3, 2> d_output = w_out_.lazyProduct(d_next_context) + d_tau_;
  ju.middleRows<3>(StateLayout::kPose).noalias() = d_next_d_output * d_output;
  if (layout_.has_increment()) {
    ju.middleRows<3>(layout_.increment) = d_output;
    ju.middleRows(layout_.previous_torque, 2 * layout_.torque_history).setZero();
    ju.middleRows<2>(layout_.previous_torque).setIdentity();
  }
  d_next_context.array().colwise() *= model_.network.beta().array();
}

// dF/dw at fixed z by unit vector-Jacobian products of the network step (eqs. 14-22): one per
// raw output (raw o = scale * O + offset) and one per context unit, then the composition.
void IdentifierStep::weight_jacobian(const Eigen::Ref<const Eigen::VectorXd>& z,
                                     const Eigen::Matrix3d& d_next_d_output,
                                     Eigen::MatrixXd& jw) const noexcept {
  const nn::ElmanNetwork& net = model_.network;
  const Eigen::Index nh = layout_.hidden, co = layout_.context;
  const auto context = z.segment(co, nh);
  jw.setZero();
  for (Eigen::Index i = 0; i < kOutputs; ++i) {
    unit_output_.setZero();
    unit_output_[i] = model_.scaling.output_scale[i];
    unit_context_.setZero();
    weight_row_.setZero();
    net.backward_step(input_, context, hidden_, unit_output_, unit_context_, d_input_, d_context_,
                      weight_row_);
    d_output_d_weights_.row(i) = weight_row_.transpose();
  }
  for (Eigen::Index j = 0; j < nh; ++j) {
    unit_output_.setZero();
    unit_context_.setZero();
    unit_context_[j] = 1.0;
    weight_row_.setZero();
    net.backward_step(input_, context, hidden_, unit_output_, unit_context_, d_input_, d_context_,
                      weight_row_);
    jw.row(co + j) = weight_row_.transpose();
  }
  jw.middleRows<3>(StateLayout::kPose) = d_next_d_output * d_output_d_weights_;
  if (layout_.has_increment()) jw.middleRows<3>(layout_.increment) = d_output_d_weights_;
}

namespace {

// What the tangent step reads: the layers in raw units and the step's slopes and composition.
struct TangentLayers {
  const Eigen::MatrixXd& vh_fed;                // hidden x fed
  Eigen::Map<const Eigen::MatrixXd> vc;         // hidden x hidden
  const Eigen::MatrixXd& w_out;                 // 3 x hidden
  const Eigen::MatrixXd& d_fed;                 // 3 x fed
  const Eigen::VectorXd &slope, &alpha, &beta;  // hidden
  const Eigen::Matrix3d &d_next_d_pose, &d_next_d_output;
};

// One direction at a time, every vector of the network's size (fixed when NH and NF are), so
// that the products unroll. `hidden` is workspace [hidden].
template <int NH, int NF>
void tangent_columns(const TangentLayers& l, const StateLayout& z,
                     const Eigen::Ref<const Eigen::MatrixXd>& d_state,
                     Eigen::Ref<Eigen::MatrixXd> d_next, Eigen::VectorXd& hidden) {
  using Hidden = Eigen::Matrix<double, NH, 1>;
  using Fed = Eigen::Matrix<double, NF, 1>;
  const Eigen::Index nh = l.slope.size(), nf = l.vh_fed.cols();
  const bool increment = z.has_increment();
  const Eigen::Map<const Eigen::Matrix<double, NH, NF>> vh(l.vh_fed.data(), nh, nf);
  const Eigen::Map<const Eigen::Matrix<double, NH, NH>> vc(l.vc.data(), nh, nh);
  const Eigen::Map<const Eigen::Matrix<double, 3, NH>> w(l.w_out.data(), 3, nh);
  const Eigen::Map<const Eigen::Matrix<double, 3, NF>> d(l.d_fed.data(), 3, nf);
  const Eigen::Map<const Hidden> slope(l.slope.data(), nh), alpha(l.alpha.data(), nh),
      beta(l.beta.data(), nh);
  Eigen::Map<Hidden> dh(hidden.data(), nh);
  for (Eigen::Index c = 0; c < d_state.cols(); ++c) {
    const double* in = d_state.col(c).data();
    double* out = d_next.col(c).data();
    const Eigen::Map<const Fed> d_fed(in + z.fed_back, nf);
    const Eigen::Map<const Hidden> d_context(in + z.context, nh);
    const Eigen::Map<const Eigen::Vector3d> d_pose(in + StateLayout::kPose);
    Eigen::Vector3d d_output;
    // In the increment form the last two fed-back inputs are tau(k-1), whose rows are zero in
    // every direction but the two of the step before's own torques: those terms are skipped.
    if constexpr (NF == 5) {
      if (increment && in[z.previous_torque] == 0.0 && in[z.previous_torque + 1] == 0.0) {
        dh.noalias() = vh.template leftCols<3>() * d_fed.template head<3>();
        d_output.noalias() = d.template leftCols<3>() * d_fed.template head<3>();
      } else {
        dh.noalias() = vh * d_fed;
        d_output.noalias() = d * d_fed;
      }
    } else {
      dh.noalias() = vh * d_fed;
      d_output.noalias() = d * d_fed;
    }
    dh.noalias() += vc * d_context;
    dh.array() *= slope.array();
    d_output.noalias() += w * dh;
    Eigen::Map<Eigen::Vector3d>(out + StateLayout::kPose).noalias() =
        l.d_next_d_output * d_output + l.d_next_d_pose * d_pose;
    if (increment) {
      Eigen::Map<Eigen::Vector3d>(out + z.increment) = d_output;
      const Eigen::Index first = z.previous_torque;
      for (Eigen::Index i = 2 * z.torque_history - 1; i >= 2; --i)
        out[first + i] = in[first + i - 2];
      out[first] = out[first + 1] = 0.0;
    }
    Eigen::Map<Hidden>(out + z.context, nh) = alpha.cwiseProduct(d_context) + beta.cwiseProduct(dh);
  }
}

}  // namespace

// The chain of one step applied to m directions dz at once (all in raw units):
//   d net = VH_fed dG_fed + VC d ctx,  dh = f'(net) .* d net,  do = W dh + D_fed dG_fed,
//   d ctx' = alpha .* d ctx + beta .* dh,  d pose' = dpose'/dpose d pose + dpose'/do do,
// with dG_fed the rows of dz the fed-back inputs come from; the torque directions likewise with
// VH and D on the torque slots. hidden (fed + hidden + 6) + 3 fed + 18 multiply-adds per
// direction: 135 for the default 7-6-3 network (fed = 5).
void IdentifierStep::tangent(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                             Eigen::Ref<Eigen::VectorXd> z_next,
                             const Eigen::Ref<const Eigen::MatrixXd>& d_state_d_u,
                             Eigen::Ref<Eigen::MatrixXd> d_next_d_u,
                             Eigen::MatrixXd* d_next_d_tau) const noexcept {
  const nn::ElmanNetwork& net = model_.network;
  const Eigen::Index nh = layout_.hidden, fed = net.inputs() - kFedBackInput;
  Eigen::Matrix3d d_next_d_pose, d_next_d_output;
  const Pose next = forward(z, tau, &d_next_d_pose, &d_next_d_output);
  slope_ = nn::bipolar_sigmoid_derivative_from_output(hidden_.array()).matrix();
  const TangentLayers layers{vh_fed_,     net.VC(),   w_out_,        d_fed_,         slope_,
                             net.alpha(), net.beta(), d_next_d_pose, d_next_d_output};
  // Fixed sizes for the default topology (7-6-3 increment form), its form with two torques back
  // (9-6-3) and the paper's (5-6-3).
  if (nh == 6 && fed == 5) {
    tangent_columns<6, 5>(layers, layout_, d_state_d_u, d_next_d_u, hidden_work_);
  } else if (nh == 6 && fed == 7) {
    tangent_columns<6, 7>(layers, layout_, d_state_d_u, d_next_d_u, hidden_work_);
  } else if (nh == 6 && fed == 3) {
    tangent_columns<6, 3>(layers, layout_, d_state_d_u, d_next_d_u, hidden_work_);
  } else {
    tangent_columns<Eigen::Dynamic, Eigen::Dynamic>(layers, layout_, d_state_d_u, d_next_d_u,
                                                    hidden_work_);
  }
  if (d_next_d_tau) torque_jacobian(d_next_d_output, *d_next_d_tau);
  write_next(z, next, tau, z_next);
}

// The transpose of the chain above, for weights w on z_next:
//   w_o = (dpose'/do)^T w_pose' [+ w_o' (increment)],  w_h = W^T w_o + beta .* w_ctx',
//   w_net = f'(net) .* w_h,  w_pose = (dpose'/dpose)^T w_pose',
//   w_fed = D_fed^T w_o + VH_fed^T w_net,  w_ctx = alpha .* w_ctx' + VC^T w_net,
//   w_tau = D_tau^T w_o + VH_tau^T w_net [+ w_tau' (increment: tau(k) is stored in z_next)].
void IdentifierStep::adjoint(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                             const Eigen::Ref<const Eigen::VectorXd>& w_next,
                             Eigen::Ref<Eigen::VectorXd> w_state, Torques& w_tau) const noexcept {
  const nn::ElmanNetwork& net = model_.network;
  const Eigen::Index nh = layout_.hidden, co = layout_.context;
  const Eigen::Index fed = net.inputs() - kFedBackInput;
  const bool increment = layout_.has_increment();
  Eigen::Matrix3d d_next_d_pose, d_next_d_output;
  (void)forward(z, tau, &d_next_d_pose, &d_next_d_output);
  const auto w_pose_next = w_next.segment<3>(StateLayout::kPose);
  const auto w_context_next = w_next.segment(co, nh);
  Eigen::Vector3d w_output = d_next_d_output.transpose() * w_pose_next;
  if (increment) w_output += w_next.segment<3>(layout_.increment);
  Eigen::VectorXd& w_hidden = hidden_work_;  // w_h, then w_net
  w_hidden.noalias() = w_out_.transpose().lazyProduct(w_output);
  w_hidden.array() += net.beta().array() * w_context_next.array();
  w_hidden.array() *= nn::bipolar_sigmoid_derivative_from_output(hidden_.array());
  w_state.setZero();
  w_state.segment<3>(StateLayout::kPose).noalias() = d_next_d_pose.transpose() * w_pose_next;
  w_state.segment(layout_.fed_back, fed).noalias() +=
      d_fed_.transpose().lazyProduct(w_output) + vh_fed_.transpose().lazyProduct(w_hidden);
  w_state.segment(co, nh).noalias() =
      net.alpha().cwiseProduct(w_context_next) + net.VC().transpose().lazyProduct(w_hidden);
  w_tau.noalias() =
      d_tau_.transpose().lazyProduct(w_output) + vh_tau_.transpose().lazyProduct(w_hidden);
  if (increment) {
    const Eigen::Index first = layout_.previous_torque, shifted = 2 * (layout_.torque_history - 1);
    w_tau += w_next.segment<2>(first);
    w_state.segment(first, shifted) += w_next.segment(first + 2, shifted);
  }
}

}  // namespace anpc::ident
