#include "anpc/ident/identifier.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace anpc::ident {

namespace {
using AdaptationRow = AdaptationSettings;
const std::array kAdaptationOptions{
    options::boolean<AdaptationRow>(
        "adapt", "--adapt",
        "online adaptation of the neural identifier (true/false; default true, behind its dead "
        "zone)",
        [](AdaptationRow& s) -> bool& { return s.enabled; }),
    options::number<AdaptationRow>(
        "adapt_forgetting", "--adapt-forgetting",
        "forgetting factor of the identifier's recursive least squares, in (0, 1]", 1e-3, 1.0,
        [](AdaptationRow& s) -> double& { return s.forgetting; }),
    options::number<AdaptationRow>(
        "adapt_initial_covariance", "--adapt-p0",
        "initial covariance of the recursive least squares (trust in the offline weights: "
        "smaller is more trust)",
        1e-12, 1e6, [](AdaptationRow& s) -> double& { return s.initial_covariance; }),
    options::number<AdaptationRow>(
        "adapt_dead_zone_m", "--adapt-dead-zone",
        "adapt only while the identifier's smoothed one-step position error exceeds this "
        "and the sensor's position noise [m] (default 0.003; 0 and an ideal sensor: "
        "always adapt)",
        0.0, kUnbounded, [](AdaptationRow& s) -> double& { return s.dead_zone_m; }),
    options::number<AdaptationRow>(
        "adapt_change_covariance", "--adapt-change-p",
        "the recursive least squares' covariance after a detected change", 1e-12, 1e6,
        [](AdaptationRow& s) -> double& { return s.change_covariance; }),
};
}  // namespace

std::span<const Option<AdaptationSettings>> adaptation_options() { return kAdaptationOptions; }

void AdaptationSettings::validate() const {
  check_options(adaptation_options(), *this, "adaptation");
  if (!(std::isfinite(learning_rate) && learning_rate >= 0.0)) {
    throw std::invalid_argument("adaptation: learning_rate must be finite and >= 0");
  }
  if (!(std::isfinite(gradient_clip) && gradient_clip > 0.0)) {
    throw std::invalid_argument("adaptation: gradient_clip must be finite and > 0");
  }
  if (!(std::isfinite(max_covariance_trace) && max_covariance_trace > 0.0)) {
    throw std::invalid_argument("adaptation: max_covariance_trace must be finite and > 0");
  }
  if (!(std::isfinite(position_noise_std_m) && position_noise_std_m >= 0.0)) {
    throw std::invalid_argument("adaptation: position_noise_std_m must be finite and >= 0");
  }
  if (!(std::isfinite(change_after_steps) && change_after_steps >= 0.0)) {
    throw std::invalid_argument("adaptation: change_after_steps must be finite and >= 0");
  }
  if (!(std::isfinite(gate_window) && gate_window >= 1.0)) {
    throw std::invalid_argument("adaptation: gate_window must be finite and >= 1");
  }
}

PostureIdentifier::PostureIdentifier(IdentifierModel model, AdaptationSettings adaptation)
    : step_(std::move(model)), adaptation_(adaptation) {
  adaptation_.validate();
  const nn::ElmanNetwork& net = step_.model().network;
  const Eigen::Index nh = net.hidden(), ni = net.inputs();
  z_ = Eigen::VectorXd::Zero(layout().size);
  z_next_ = Eigen::VectorXd::Zero(layout().size);
  gradient_ = Eigen::VectorXd::Zero(net.parameter_count());
  d_input_ = Eigen::VectorXd::Zero(ni);
  d_context_ = Eigen::VectorXd::Zero(nh);
  zero_context_ = Eigen::VectorXd::Zero(nh);
  d_output_ = Eigen::VectorXd::Zero(kOutputs);
  const Eigen::Index features = nh + 1 + (net.topology().direct_input_output ? ni : 0);
  covariance_ = adaptation_.initial_covariance * Eigen::MatrixXd::Identity(features, features);
  regressor_ = Eigen::VectorXd::Zero(features);
  gain_ = regressor_;
  covariance_regressor_ = regressor_;
}

void PostureIdentifier::set_adaptation(const AdaptationSettings& adaptation) {
  adaptation.validate();
  adaptation_ = adaptation;
  covariance_.setIdentity();
  covariance_ *= adaptation_.initial_covariance;
}

void PostureIdentifier::reset(const Pose& initial) {
  z_.setZero();
  z_.segment<3>(StateLayout::kPose) = initial;
  last_prediction_ = initial;
  last_error_ = 0.0;
  status_ = Status::Ok;
  gate_mean_square_ = 0.0;
  gate_open_steps_ = 0;
  changes_detected_ = 0;
  measured_steps_ = kMeasuredBeforeLearning;
  adaptation_updates_ = 0;
  observed_ = 0;
  for (Eigen::VectorXd& phase : phase_states_) phase = z_;
  for (Torques& tau : torque_ring_) tau.setZero();  // at rest before the start
}

void PostureIdentifier::set_control_phases(int phases) {
  if (phases < 1 || phases > 1000) {
    throw std::invalid_argument("identifier: control phases must be in [1, 1000]");
  }
  phases_ = phases;
  phase_states_.assign(phases > 1 ? static_cast<std::size_t>(phases) : 0, z_);
  torque_ring_.assign(phases > 1 ? static_cast<std::size_t>(phases) : 0, Torques::Zero());
  reset(z_.segment<3>(StateLayout::kPose));
}

void PostureIdentifier::current_state(Eigen::Ref<Eigen::VectorXd> z) const noexcept { z = z_; }

void PostureIdentifier::step(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                             Eigen::Ref<Eigen::VectorXd> z_next, Eigen::MatrixXd* d_next_d_state,
                             Eigen::MatrixXd* d_next_d_tau) const noexcept {
  step_.step(z, tau, z_next, {d_next_d_state, d_next_d_tau, nullptr});
}

void PostureIdentifier::step_sensitivity(const Eigen::Ref<const Eigen::VectorXd>& z,
                                         const Torques& tau, Eigen::Ref<Eigen::VectorXd> z_next,
                                         const Eigen::Ref<const Eigen::MatrixXd>& d_state_d_u,
                                         Eigen::Ref<Eigen::MatrixXd> d_next_d_u,
                                         Eigen::MatrixXd* d_next_d_tau) const noexcept {
  step_.tangent(z, tau, z_next, d_state_d_u, d_next_d_u, d_next_d_tau);
}

bool PostureIdentifier::step_adjoint(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                                     const Eigen::Ref<const Eigen::VectorXd>& w_next,
                                     Eigen::Ref<Eigen::VectorXd> w_state,
                                     Torques& w_tau) const noexcept {
  step_.adjoint(z, tau, w_next, w_state, w_tau);
  return true;
}

bool PostureIdentifier::mean_velocity(const Eigen::Ref<const Eigen::VectorXd>& z,
                                      const Torques& /*last_tau*/, Eigen::Vector2d& velocity,
                                      Eigen::MatrixXd* d_velocity_d_state) const noexcept {
  const IdentifierModel& m = model();
  if (m.form != ModelForm::Increment || m.coordinates != IncrementCoordinates::Arc) return false;
  const double ts = m.sample_time_s;
  // o(k-1) = (arc length, w, dtheta) in arc coordinates (model.hpp).
  const Eigen::Index arc_length = layout().increment, heading_change = layout().increment + 2;
  velocity = {z[arc_length] / ts, z[heading_change] / ts};
  if (d_velocity_d_state) {
    d_velocity_d_state->setZero();
    (*d_velocity_d_state)(0, arc_length) = 1.0 / ts;
    (*d_velocity_d_state)(1, heading_change) = 1.0 / ts;
  }
  return true;
}

void PostureIdentifier::observe(const Pose& measured, const Torques& last_applied) noexcept {
  if (phases_ == 1) {
    observe_step(measured, last_applied, true);
    return;
  }
  if (!last_applied.allFinite()) {
    status_ = Status::InvalidInput;
    return;
  }
  const auto phase = static_cast<std::size_t>(observed_ % phases_);
  torque_ring_[phase] = last_applied;
  Torques mean = Torques::Zero();
  Torques low = last_applied, high = last_applied;
  for (const Torques& tau : torque_ring_) {
    mean += tau;
    low = low.cwiseMin(tau);
    high = high.cwiseMax(tau);
  }
  mean /= static_cast<double>(phases_);
  // The model learnt torques held over its step. A step whose torques varied more than a tenth
  // of the torque's training scale is not such a pattern (its mean misses how early the torque
  // came): the model steps through it, and does not learn from it.
  constexpr double kHeldSpread = 0.1;
  const Eigen::Vector2d spread = (high - low).cwiseQuotient(model().scaling.input_scale.head<2>());
  z_ = phase_states_[phase];
  observe_step(measured, mean, phase == 0 && spread.maxCoeff() <= kHeldSpread);
  phase_states_[phase] = z_;
  ++observed_;
}

void PostureIdentifier::observe_step(const Pose& measured, const Torques& last_applied,
                                     bool may_adapt) noexcept {
  if (!measured.allFinite() || !last_applied.allFinite()) {
    status_ = Status::InvalidInput;
    if (!last_applied.allFinite()) return;
    // A lost measurement: one parallel-mode step (no adaptation), so that the next measurement
    // is compared with the prediction for its own sample.
    step(z_, last_applied, z_next_, nullptr, nullptr);
    if (z_next_.allFinite()) z_ = z_next_;
    measured_steps_ = 0;
    return;
  }
  // The steps after a lost sample start from a state the model predicted (its pose, and the
  // increment and context it carries into the next step): the model steps through them and
  // learns nothing from them.
  may_adapt = may_adapt && measured_steps_ >= kMeasuredBeforeLearning && !held_;
  ++measured_steps_;
  step(z_, last_applied, z_next_, nullptr, nullptr);
  const IdentifierModel& m = model();
  const Pose pose = z_.segment<3>(StateLayout::kPose);
  last_prediction_ = z_next_.segment<3>(StateLayout::kPose);
  const Eigen::Vector3d target = output_target(m.form, m.coordinates, pose, measured);
  status_ = z_next_.allFinite() ? Status::Ok : Status::NonFinite;
  if (status_ == Status::Ok) {
    const Pose error = pose_error(measured, last_prediction_);
    last_error_ = error.squaredNorm();
    const bool open = adaptation_.enabled && may_adapt && gate_open(error);
    if (adaptation_.enabled && may_adapt) detect_change(open);
    if (open) {
      ++adaptation_updates_;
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
  z_.segment<3>(StateLayout::kPose) = measured;
  if (layout().has_increment()) {
    z_.segment<3>(layout().increment) = encode_increment(m.coordinates, pose, measured);
    z_.segment<2>(layout().previous_torque) = last_applied;
  }
}

bool PostureIdentifier::gate_open(const Pose& error) noexcept {
  const double square = error.head<2>().squaredNorm();
  gate_mean_square_ += (square - gate_mean_square_) / adaptation_.gate_window;
  const double zone = adaptation_.effective_dead_zone_m();
  return gate_mean_square_ > zone * zone;
}

double PostureIdentifier::gate_error_m() const { return std::sqrt(gate_mean_square_); }

void PostureIdentifier::detect_change(bool gate_open) noexcept {
  if (!gate_open) {
    gate_open_steps_ = 0;  // re-armed
    return;
  }
  ++gate_open_steps_;
  if (adaptation_.change_after_steps > 0.0 &&
      static_cast<double>(gate_open_steps_) == std::ceil(adaptation_.change_after_steps) &&
      adaptation_.method == AdaptationSettings::Method::RecursiveLeastSquares) {
    covariance_.setIdentity();
    covariance_ *= adaptation_.change_covariance;
    ++changes_detected_;
  }
}

// One series-parallel gradient step on 1/2 |O(k) - O*(k)|^2 (scaled), the context held.
void PostureIdentifier::adapt(const Eigen::Vector3d& target_raw) noexcept {
  const nn::ElmanNetwork& net = model().network;
  const Scaling& sc = model().scaling;
  d_output_ = step_.output() - (target_raw - sc.output_offset).cwiseQuotient(sc.output_scale);
  gradient_.setZero();
  net.backward_step(step_.input(), z_.segment(layout().context, layout().hidden), step_.hidden(),
                    d_output_, zero_context_, d_input_, d_context_, gradient_);
  const double norm = gradient_.norm();
  if (!std::isfinite(norm)) return;
  const double clip = norm > adaptation_.gradient_clip ? adaptation_.gradient_clip / norm : 1.0;
  step_.network().mutable_parameters() -= (adaptation_.learning_rate * clip) * gradient_;
  step_.refresh();
}

// Recursive least squares with forgetting on the output layer: O = [W Wb D] (h, 1, G) is linear
// in those weights, with one regressor for the three outputs, so one covariance serves them all.
void PostureIdentifier::adapt_recursive_least_squares(const Eigen::Vector3d& target_raw) noexcept {
  nn::ElmanNetwork& net = step_.network();
  const Scaling& sc = model().scaling;
  const Eigen::Index nh = net.hidden();
  const bool direct = net.topology().direct_input_output;
  regressor_.head(nh) = step_.hidden();
  regressor_[nh] = 1.0;
  if (direct) regressor_.tail(net.inputs()) = step_.input();
  d_output_ =
      (target_raw - sc.output_offset).cwiseQuotient(sc.output_scale) - step_.output();  // error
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
  step_.refresh();
}

}  // namespace anpc::ident
