#include "anpc/ident/identifier.hpp"

#include <cmath>
#include <stdexcept>

#include "anpc/nn/activation.hpp"

namespace anpc::ident {

void AdaptationSettings::validate() const {
  if (!(std::isfinite(learning_rate) && learning_rate >= 0.0)) {
    throw std::invalid_argument("adaptation: learning_rate must be finite and >= 0");
  }
  if (!(std::isfinite(gradient_clip) && gradient_clip > 0.0)) {
    throw std::invalid_argument("adaptation: gradient_clip must be finite and > 0");
  }
  if (!(forgetting > 0.0 && forgetting <= 1.0)) {
    throw std::invalid_argument("adaptation: forgetting must be in (0, 1]");
  }
  if (!(std::isfinite(initial_covariance) && initial_covariance > 0.0) ||
      !(std::isfinite(max_covariance_trace) && max_covariance_trace > 0.0)) {
    throw std::invalid_argument("adaptation: covariances must be finite and > 0");
  }
}

PostureIdentifier::PostureIdentifier(IdentifierModel model, AdaptationSettings adaptation)
    : model_(std::move(model)), adaptation_(adaptation) {
  model_.validate();
  adaptation_.validate();
  const auto nh = static_cast<int>(model_.network.hidden());
  const auto ni = model_.network.inputs();
  if (model_.form == ModelForm::Increment) {
    increment_offset_ = 3;
    previous_torque_offset_ = 6;
    context_offset_ = 8;
  } else {
    context_offset_ = 3;
  }
  state_size_ = context_offset_ + nh;
  z_ = Eigen::VectorXd::Zero(state_size_);
  z_next_ = Eigen::VectorXd::Zero(state_size_);
  raw_input_ = Eigen::VectorXd::Zero(ni);
  input_ = Eigen::VectorXd::Zero(ni);
  hidden_ = Eigen::VectorXd::Zero(nh);
  output_ = Eigen::VectorXd::Zero(kOutputs);
  next_context_ = Eigen::VectorXd::Zero(nh);
  jacobians_ = model_.network.make_step_jacobians();
  d_output_d_state_ = Eigen::MatrixXd::Zero(kOutputs, state_size_);
  gradient_ = Eigen::VectorXd::Zero(model_.network.parameter_count());
  d_input_ = Eigen::VectorXd::Zero(ni);
  d_context_ = Eigen::VectorXd::Zero(nh);
  zero_context_ = Eigen::VectorXd::Zero(nh);
  d_output_ = Eigen::VectorXd::Zero(kOutputs);
  const Eigen::Index features = nh + 1 + (model_.network.topology().direct_input_output ? ni : 0);
  covariance_ = adaptation_.initial_covariance * Eigen::MatrixXd::Identity(features, features);
  regressor_ = Eigen::VectorXd::Zero(features);
  gain_ = regressor_;
  covariance_regressor_ = regressor_;
  slope_ = Eigen::VectorXd::Zero(nh);
  hidden_work_ = Eigen::VectorXd::Zero(nh);
  vh_fed_ = Eigen::MatrixXd::Zero(nh, ni - 2);
  vh_tau_ = Eigen::MatrixXd::Zero(nh, 2);
  w_out_ = Eigen::MatrixXd::Zero(kOutputs, nh);
  d_fed_ = Eigen::MatrixXd::Zero(kOutputs, ni - 2);
  d_tau_ = Eigen::MatrixXd::Zero(kOutputs, 2);
  refresh_scaled_weights();
}

void PostureIdentifier::refresh_scaled_weights() noexcept {
  const nn::ElmanNetwork& net = model_.network;
  const Scaling& sc = model_.scaling;
  const Eigen::Index fed = net.inputs() - 2;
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

void PostureIdentifier::set_adaptation(const AdaptationSettings& adaptation) {
  adaptation.validate();
  adaptation_ = adaptation;
  covariance_.setIdentity();
  covariance_ *= adaptation_.initial_covariance;
}

void PostureIdentifier::reset(const Pose& initial) {
  z_.setZero();
  z_.head<3>() = initial;
  last_prediction_ = initial;
  last_error_ = 0.0;
  status_ = Status::Ok;
}

void PostureIdentifier::current_state(Eigen::Ref<Eigen::VectorXd> z) const noexcept { z = z_; }

Pose PostureIdentifier::forward(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                                Eigen::Matrix3d* d_next_d_pose,
                                Eigen::Matrix3d* d_next_d_output) const noexcept {
  const nn::ElmanNetwork& net = model_.network;
  const Scaling& sc = model_.scaling;
  const bool increment = model_.form == ModelForm::Increment;
  const Eigen::Index nh = net.hidden(), co = context_offset_;
  const Pose pose = z.head<3>();
  const Eigen::Vector3d o_prev =
      increment ? Eigen::Vector3d(z.segment<3>(3)) : Eigen::Vector3d::Zero();
  const Torques tau_prev = increment ? Torques(z.segment<2>(6)) : Torques::Zero();

  // Eqs. 65, 67, 11 on the scaled input, then eq. 12.
  raw_input(model_.form, tau, pose, o_prev, tau_prev, raw_input_);
  input_ = (raw_input_ - sc.input_offset).cwiseQuotient(sc.input_scale);
  net.forward_step(input_, z.segment(co, nh), hidden_, output_);
  net.update_context(z.segment(co, nh), hidden_, next_context_);
  increment_ = output_.cwiseProduct(sc.output_scale) + sc.output_offset;
  return next_pose(model_.form, model_.coordinates, pose, increment_, d_next_d_pose,
                   d_next_d_output);
}

void PostureIdentifier::write_next(const Pose& next, const Torques& tau,
                                   Eigen::Ref<Eigen::VectorXd> z_next) const noexcept {
  z_next.head<3>() = next;
  if (model_.form == ModelForm::Increment) {
    z_next.segment<3>(3) = increment_;
    z_next.segment<2>(6) = tau;
  }
  z_next.segment(context_offset_, model_.network.hidden()) = next_context_;
}

void PostureIdentifier::step(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                             Eigen::Ref<Eigen::VectorXd> z_next, Eigen::MatrixXd* d_next_d_state,
                             Eigen::MatrixXd* d_next_d_tau) const noexcept {
  const nn::ElmanNetwork& net = model_.network;
  const Scaling& sc = model_.scaling;
  const bool increment = model_.form == ModelForm::Increment;
  const Eigen::Index nh = net.hidden(), co = context_offset_;
  Eigen::Matrix3d d_next_d_pose, d_next_d_output;
  const bool jacobians = d_next_d_state || d_next_d_tau;
  const Pose next =
      forward(z, tau, jacobians ? &d_next_d_pose : nullptr, jacobians ? &d_next_d_output : nullptr);

  if (d_next_d_state) {
    net.step_jacobians(hidden_, jacobians_);
    const auto& j = jacobians_;
    // Where the fed-back slots G(2..) come from in z: o(k-1), tau(k-1) or the pose.
    const int fed_from = increment ? 3 : 0;
    Eigen::MatrixXd& jx = *d_next_d_state;
    jx.setZero();
    d_output_d_state_.setZero();
    for (Eigen::Index i = kFedBackInput; i < net.inputs(); ++i) {
      const Eigen::Index col = fed_from + (i - kFedBackInput);
      d_output_d_state_.col(col) =
          sc.output_scale.cwiseProduct(j.d_output_d_input.col(i)) / sc.input_scale[i];
      jx.block(co, col, nh, 1) = j.d_next_context_d_input.col(i) / sc.input_scale[i];
    }
    d_output_d_state_.middleCols(co, nh).noalias() =
        sc.output_scale.asDiagonal() * j.d_output_d_context;
    jx.block(co, co, nh, nh) = j.d_next_context_d_context;
    jx.topRows<3>().noalias() = d_next_d_output * d_output_d_state_;
    jx.topLeftCorner<3, 3>() += d_next_d_pose;
    if (increment) jx.middleRows<3>(3) = d_output_d_state_;
  }
  if (d_next_d_tau) {
    slope_ = nn::bipolar_sigmoid_derivative_from_output(hidden_.array()).matrix();
    torque_jacobian(d_next_d_output, *d_next_d_tau);
  }
  write_next(next, tau, z_next);  // last, so that z_next may be z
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
void tangent_columns(const TangentLayers& l, Eigen::Index fed_from, Eigen::Index co, bool increment,
                     const Eigen::Ref<const Eigen::MatrixXd>& d_state,
                     Eigen::Ref<Eigen::MatrixXd> d_next, Eigen::VectorXd& hidden) {
  using Hidden = Eigen::Matrix<double, NH, 1>;
  using Fed = Eigen::Matrix<double, NF, 1>;
  const Eigen::Index nh = l.slope.size(), nf = l.vh_fed.cols();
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
    const Eigen::Map<const Fed> d_fed(in + fed_from, nf);
    const Eigen::Map<const Hidden> d_context(in + co, nh);
    const Eigen::Map<const Eigen::Vector3d> d_pose(in);
    Eigen::Vector3d d_output;
    // In the increment form the last two fed-back inputs are tau(k-1), whose rows are zero in
    // every direction but the two of the step before's own torques: those terms are skipped.
    if constexpr (NF == 5) {
      if (increment && in[fed_from + 3] == 0.0 && in[fed_from + 4] == 0.0) {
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
    Eigen::Map<Eigen::Vector3d>(out).noalias() =
        l.d_next_d_output * d_output + l.d_next_d_pose * d_pose;
    if (increment) {
      Eigen::Map<Eigen::Vector3d>(out + 3) = d_output;
      out[6] = out[7] = 0.0;
    }
    Eigen::Map<Hidden>(out + co, nh) = alpha.cwiseProduct(d_context) + beta.cwiseProduct(dh);
  }
}

}  // namespace

// dF/dtau through the layers in raw units, at the point forward() left (slope_ current):
//   dh = f'(net) .* VH_tau,  do = W dh + D_tau,  d ctx' = beta .* dh,  d pose' = dpose'/do do,
// and in the increment form o(k) and tau(k) stored in z_next.
void PostureIdentifier::torque_jacobian(const Eigen::Matrix3d& d_next_d_output,
                                        Eigen::MatrixXd& ju) const noexcept {
  const Eigen::Index nh = model_.network.hidden();
  auto d_next_context = ju.middleRows(context_offset_, nh);
  d_next_context = slope_.asDiagonal() * vh_tau_;  // dh
  const Eigen::Matrix<double, 3, 2> d_output = w_out_.lazyProduct(d_next_context) + d_tau_;
  ju.topRows<3>().noalias() = d_next_d_output * d_output;
  if (model_.form == ModelForm::Increment) {
    ju.middleRows<3>(3) = d_output;
    ju.middleRows<2>(6).setIdentity();
  }
  d_next_context.array().colwise() *= model_.network.beta().array();
}

// The chain of one step applied to m directions dz at once (all in raw units):
//   d net = VH_fed dG_fed + VC d ctx,  dh = f'(net) .* d net,  do = W dh + D_fed dG_fed,
//   d ctx' = alpha .* d ctx + beta .* dh,  d pose' = dpose'/dpose d pose + dpose'/do do,
// with dG_fed the rows of dz the fed-back inputs come from; the torque directions likewise with
// VH and D on the torque slots. hidden (fed + hidden + 6) + 3 fed + 18 multiply-adds per
// direction: 135 for the default 7-6-3 network (fed = 5).
void PostureIdentifier::step_sensitivity(const Eigen::Ref<const Eigen::VectorXd>& z,
                                         const Torques& tau, Eigen::Ref<Eigen::VectorXd> z_next,
                                         const Eigen::Ref<const Eigen::MatrixXd>& d_state_d_u,
                                         Eigen::Ref<Eigen::MatrixXd> d_next_d_u,
                                         Eigen::MatrixXd* d_next_d_tau) const noexcept {
  const nn::ElmanNetwork& net = model_.network;
  const bool increment = model_.form == ModelForm::Increment;
  const Eigen::Index nh = net.hidden(), co = context_offset_, fed = net.inputs() - 2;
  const Eigen::Index fed_from = increment ? 3 : 0;
  Eigen::Matrix3d d_next_d_pose, d_next_d_output;
  const Pose next = forward(z, tau, &d_next_d_pose, &d_next_d_output);
  slope_ = nn::bipolar_sigmoid_derivative_from_output(hidden_.array()).matrix();
  const TangentLayers layers{vh_fed_,     net.VC(),   w_out_,        d_fed_,         slope_,
                             net.alpha(), net.beta(), d_next_d_pose, d_next_d_output};
  // Fixed sizes for the default topology (7-6-3 increment form) and the paper's (5-6-3).
  if (nh == 6 && fed == 5) {
    tangent_columns<6, 5>(layers, fed_from, co, increment, d_state_d_u, d_next_d_u, hidden_work_);
  } else if (nh == 6 && fed == 3) {
    tangent_columns<6, 3>(layers, fed_from, co, increment, d_state_d_u, d_next_d_u, hidden_work_);
  } else {
    tangent_columns<Eigen::Dynamic, Eigen::Dynamic>(layers, fed_from, co, increment, d_state_d_u,
                                                    d_next_d_u, hidden_work_);
  }
  if (d_next_d_tau) torque_jacobian(d_next_d_output, *d_next_d_tau);
  write_next(next, tau, z_next);
}

// The transpose of the chain above, for weights w on z_next:
//   w_o = (dpose'/do)^T w_pose' [+ w_o' (increment)],  w_h = W^T w_o + beta .* w_ctx',
//   w_net = f'(net) .* w_h,  w_pose = (dpose'/dpose)^T w_pose',
//   w_fed = D_fed^T w_o + VH_fed^T w_net,  w_ctx = alpha .* w_ctx' + VC^T w_net,
//   w_tau = D_tau^T w_o + VH_tau^T w_net [+ w_tau' (increment: tau(k) is stored in z_next)].
bool PostureIdentifier::step_adjoint(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                                     const Eigen::Ref<const Eigen::VectorXd>& w_next,
                                     Eigen::Ref<Eigen::VectorXd> w_state,
                                     Torques& w_tau) const noexcept {
  const nn::ElmanNetwork& net = model_.network;
  const bool increment = model_.form == ModelForm::Increment;
  const Eigen::Index nh = net.hidden(), co = context_offset_, fed = net.inputs() - 2;
  const Eigen::Index fed_from = increment ? 3 : 0;
  Eigen::Matrix3d d_next_d_pose, d_next_d_output;
  (void)forward(z, tau, &d_next_d_pose, &d_next_d_output);
  const auto w_context_next = w_next.segment(co, nh);
  Eigen::Vector3d w_output = d_next_d_output.transpose() * w_next.head<3>();
  if (increment) w_output += w_next.segment<3>(3);
  Eigen::VectorXd& w_hidden = hidden_work_;  // w_h, then w_net
  w_hidden.noalias() = w_out_.transpose().lazyProduct(w_output);
  w_hidden.array() += net.beta().array() * w_context_next.array();
  w_hidden.array() *= nn::bipolar_sigmoid_derivative_from_output(hidden_.array());
  w_state.setZero();
  w_state.head<3>().noalias() = d_next_d_pose.transpose() * w_next.head<3>();
  w_state.segment(fed_from, fed).noalias() +=
      d_fed_.transpose().lazyProduct(w_output) + vh_fed_.transpose().lazyProduct(w_hidden);
  w_state.segment(co, nh).noalias() =
      net.alpha().cwiseProduct(w_context_next) + net.VC().transpose().lazyProduct(w_hidden);
  w_tau.noalias() =
      d_tau_.transpose().lazyProduct(w_output) + vh_tau_.transpose().lazyProduct(w_hidden);
  if (increment) w_tau += w_next.segment<2>(6);
  return true;
}

bool PostureIdentifier::mean_velocity(const Eigen::Ref<const Eigen::VectorXd>& z,
                                      const Torques& /*last_tau*/, Eigen::Vector2d& velocity,
                                      Eigen::MatrixXd* d_velocity_d_state) const noexcept {
  if (model_.form != ModelForm::Increment || model_.coordinates != IncrementCoordinates::Arc) {
    return false;
  }
  const double ts = model_.sample_time_s;
  velocity = {z[increment_offset_] / ts, z[increment_offset_ + 2] / ts};
  if (d_velocity_d_state) {
    d_velocity_d_state->setZero();
    (*d_velocity_d_state)(0, increment_offset_) = 1.0 / ts;
    (*d_velocity_d_state)(1, increment_offset_ + 2) = 1.0 / ts;
  }
  return true;
}

void PostureIdentifier::observe(const Pose& measured, const Torques& last_applied) noexcept {
  if (!measured.allFinite() || !last_applied.allFinite()) {
    status_ = Status::InvalidInput;
    if (!last_applied.allFinite()) return;
    // A lost measurement: one parallel-mode step (no adaptation), so that the next measurement
    // is compared with the prediction for its own sample.
    step(z_, last_applied, z_next_, nullptr, nullptr);
    if (z_next_.allFinite()) z_ = z_next_;
    return;
  }
  step(z_, last_applied, z_next_, nullptr, nullptr);
  const Pose pose = z_.head<3>();
  last_prediction_ = z_next_.head<3>();
  const Eigen::Vector3d target = output_target(model_.form, model_.coordinates, pose, measured);
  status_ = z_next_.allFinite() ? Status::Ok : Status::NonFinite;
  if (status_ == Status::Ok) {
    last_error_ = pose_error(measured, last_prediction_).squaredNorm();
    if (adaptation_.enabled) {
      if (adaptation_.method == AdaptationSettings::Method::Gradient) {
        adapt(target);
      } else {
        adapt_recursive_least_squares(target);
      }
    }
  } else {
    z_next_.setZero();  // start the recurrence over from the measurement
    last_error_ = 0.0;
  }
  z_ = z_next_;
  z_.head<3>() = measured;
  if (model_.form == ModelForm::Increment) {
    z_.segment<3>(3) = encode_increment(model_.coordinates, pose, measured);
    z_.segment<2>(6) = last_applied;
  }
}

// One series-parallel gradient step on 1/2 |O(k) - O*(k)|^2 (scaled), the context held.
void PostureIdentifier::adapt(const Eigen::Vector3d& target_raw) noexcept {
  const nn::ElmanNetwork& net = model_.network;
  const Scaling& sc = model_.scaling;
  d_output_ = output_ - (target_raw - sc.output_offset).cwiseQuotient(sc.output_scale);
  gradient_.setZero();
  net.backward_step(input_, z_.segment(context_offset_, net.hidden()), hidden_, d_output_,
                    zero_context_, d_input_, d_context_, gradient_);
  const double norm = gradient_.norm();
  if (!std::isfinite(norm)) return;
  const double clip = norm > adaptation_.gradient_clip ? adaptation_.gradient_clip / norm : 1.0;
  model_.network.mutable_parameters() -= (adaptation_.learning_rate * clip) * gradient_;
  refresh_scaled_weights();
}

// Recursive least squares with forgetting on the output layer: O = [W Wb D] (h, 1, G) is linear
// in those weights, with one regressor for the three outputs, so one covariance serves them all.
void PostureIdentifier::adapt_recursive_least_squares(const Eigen::Vector3d& target_raw) noexcept {
  nn::ElmanNetwork& net = model_.network;
  const Scaling& sc = model_.scaling;
  const Eigen::Index nh = net.hidden();
  const bool direct = net.topology().direct_input_output;
  regressor_.head(nh) = hidden_;
  regressor_[nh] = 1.0;
  if (direct) regressor_.tail(net.inputs()) = input_;
  d_output_ = (target_raw - sc.output_offset).cwiseQuotient(sc.output_scale) - output_;  // error
  const double lambda =
      covariance_.trace() > adaptation_.max_covariance_trace ? 1.0 : adaptation_.forgetting;
  covariance_regressor_.noalias() = covariance_ * regressor_;
  const double denominator = lambda + regressor_.dot(covariance_regressor_);
  if (!(denominator > 0.0) || !d_output_.allFinite()) return;
  gain_ = covariance_regressor_ / denominator;
  net.W().noalias() += d_output_ * gain_.head(nh).transpose();
  net.Wb() += d_output_ * gain_[nh];
  if (direct) net.D().noalias() += d_output_ * gain_.tail(net.inputs()).transpose();
  covariance_.noalias() -= gain_ * covariance_regressor_.transpose();
  covariance_ /= lambda;
  refresh_scaled_weights();
}

}  // namespace anpc::ident
