#include "anpc/control/neural_feedforward.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "anpc/plant/kinematics.hpp"

namespace anpc::control {

std::string_view to_string(FeedforwardInputs inputs) {
  return inputs == FeedforwardInputs::Increment ? "increment" : "paper";
}
std::string_view to_string(PresentState present) {
  return present == PresentState::Reference ? "reference" : "measured";
}

// ---- Inputs and model ----------------------------------------------------------------------

void feedforward_input(FeedforwardInputs form, const Pose& previous, const Pose& present,
                       const Pose& desired_next, const Pose& desired_after,
                       const Torques& previous_tau, Eigen::Ref<Eigen::VectorXd> x) noexcept {
  if (form == FeedforwardInputs::Increment) {
    increment_feedforward_input(plant::arc_increment(previous, present),
                                plant::arc_increment(present, desired_next),
                                plant::arc_increment(desired_next, desired_after), x);
    return;
  }
  // The paper's absolute poses; the headings wrapped so that laps do not leave the range.
  x.segment<3>(0) = desired_next;
  x.segment<3>(3) = present;
  x[2] = wrap_angle(x[2]);
  x[5] = wrap_angle(x[5]);
  x.segment<2>(kFeedforwardPreviousTorque) = previous_tau;
}

void increment_feedforward_input(const Eigen::Vector3d& before, const Eigen::Vector3d& desired,
                                 const Eigen::Vector3d& after,
                                 Eigen::Ref<Eigen::VectorXd> x) noexcept {
  // Differences of consecutive increments, not the increments: the torques are about
  // proportional to them (accelerations), and a network would otherwise have to form small
  // differences of large inputs.
  x.segment<3>(0) = desired;
  x.segment<3>(3) = desired - before;
  x[6] = after.x() - desired.x();
  x[7] = after.z() - desired.z();
}

void FeedforwardModel::validate() const {
  if (network.inputs() != kFeedforwardInputs || network.outputs() != 2) {
    throw std::invalid_argument("feedforward model: the network must have 8 inputs and 2 outputs");
  }
  if (!(std::isfinite(sample_time_s) && sample_time_s > 0.0)) {
    throw std::invalid_argument("feedforward model: sample_time_s must be finite and > 0");
  }
  const auto& s = scaling;
  if (s.input_offset.size() != kFeedforwardInputs || s.input_scale.size() != kFeedforwardInputs) {
    throw std::invalid_argument("feedforward model: the input scaling must have 8 entries");
  }
  if (!s.input_offset.allFinite() || !s.output_offset.allFinite() ||
      !(s.input_scale.array() > 0.0).all() || !(s.output_scale.array() > 0.0).all() ||
      !s.input_scale.allFinite() || !s.output_scale.allFinite()) {
    throw std::invalid_argument(
        "feedforward model: scaling offsets must be finite and scales finite and > 0");
  }
  if (!network.parameters().allFinite()) {
    throw std::invalid_argument("feedforward model: the weights must be finite");
  }
}

void NeuralFeedforwardSettings::validate() const {
  if (!(adaptation_gain >= 0.0 && adaptation_gain <= 1.0)) {
    throw std::invalid_argument("neural feedforward: adaptation_gain must be in [0, 1]");
  }
  if (!(std::isfinite(max_step) && max_step > 0.0)) {
    throw std::invalid_argument("neural feedforward: max_step must be finite and > 0");
  }
  if (!(std::isfinite(theta_weight) && theta_weight >= 0.0)) {
    throw std::invalid_argument("neural feedforward: theta_weight must be finite and >= 0");
  }
  if (stride < 1 || stride > 1000) {
    throw std::invalid_argument("neural feedforward: stride must be in [1, 1000]");
  }
  if (adapt && stride > 1) {
    throw std::invalid_argument(
        "neural feedforward: online adaptation needs the control rate equal to the model's step "
        "(stride 1)");
  }
}

// ---- The run-time controller ---------------------------------------------------------------

NeuralFeedforward::NeuralFeedforward(FeedforwardModel model, const Predictor* predictor,
                                     NeuralFeedforwardSettings settings)
    : model_(std::move(model)), predictor_(predictor), settings_(settings) {
  model_.validate();
  settings_.validate();
  const Eigen::Index nh = model_.network.hidden();
  pending_input_ = Eigen::VectorXd::Zero(kFeedforwardInputs);
  pending_hidden_ = Eigen::VectorXd::Zero(nh);
  adaptable_input_ = pending_input_;
  adaptable_hidden_ = pending_hidden_;
  x_raw_ = pending_input_;
  x_ = pending_input_;
  hidden_ = pending_hidden_;
  output_ = Eigen::VectorXd::Zero(2);
  d_input_ = pending_input_;
  gradient_ = Eigen::VectorXd::Zero(model_.network.parameter_count());
  d_tau_d_weights_ = Eigen::MatrixXd::Zero(2, model_.network.parameter_count());
  const int nz = predictor_ ? predictor_->state_size() : 3;
  z_ = Eigen::VectorXd::Zero(nz);
  z_next_ = z_;
  d_next_d_tau_ = Eigen::MatrixXd::Zero(nz, 2);
  records_.assign(static_cast<std::size_t>(settings_.stride), Record{});
}

void NeuralFeedforward::reset(const Pose& initial) {
  have_pending_ = have_adaptable_ = false;
  for (Record& r : records_) r = Record{false, initial, initial, Torques::Zero()};
  calls_ = 0;
  status_ = Status::Ok;
  adaptation_steps_ = 0;
  cached_samples_ = 0;
  reused_windows_ = 0;
}

bool NeuralFeedforward::evaluate(Torques& tau) noexcept {
  const FeedforwardScaling& sc = model_.scaling;
  if (!x_raw_.allFinite()) {
    tau.setZero();
    status_ = Status::InvalidInput;
    return false;
  }
  x_ = (x_raw_ - sc.input_offset).cwiseQuotient(sc.input_scale);
  model_.network.forward(x_, hidden_, output_);
  tau = sc.output_offset + sc.output_scale.cwiseProduct(output_.head<2>());
  if (!tau.allFinite()) {
    tau.setZero();
    status_ = Status::NonFinite;
    return false;
  }
  return true;
}

void NeuralFeedforward::reference_torques(const ControlInput& input,
                                          std::span<Torques> out) noexcept {
  status_ = Status::Ok;
  have_pending_ = false;
  if (out.empty()) return;
  const auto& ref = input.reference;
  const std::size_t samples = out.size();
  present_sample(input, out[0]);
  if (window_is_shifted(ref, samples)) {
    // Samples 1 .. samples - 2 are the last call's 2 .. samples - 1: the same inputs through
    // the same weights. Only the new last sample is evaluated.
    ++reused_windows_;
    for (std::size_t n = 1; n + 1 < samples; ++n) out[n] = cached_torques_[n + 1];
    later_samples(ref, samples - 1, out);
  } else {
    later_samples(ref, 1, out);
  }
  remember_window(ref, out);
}

// Sample k: the measurement, or the reference (presumed in steady motion after a reset).
void NeuralFeedforward::present_sample(const ControlInput& input, Torques& tau) noexcept {
  const auto& ref = input.reference;
  if (ref.size() < 3) {  // the window is too short
    tau.setZero();
    pending_tau_ref_ = tau;
    return;
  }
  const bool measured = settings_.present == PresentState::Measured;
  const Pose present = measured ? input.measured_pose : ref[0];
  const Record& last = record();
  Pose previous;
  if (last.valid) {
    previous = measured ? last.measured : last.reference;
  } else if (measured) {
    previous = present;  // at rest after a reset
  } else {
    // One sample back along the reference's present increment: steady motion.
    previous = ref[0] - (ref[1] - ref[0]);
  }
  const Torques tau_prev = measured ? input.last_applied : last.tau_ref;
  feedforward_input(model_.inputs, previous, present, ref[1], ref[2], tau_prev, x_raw_);
  if (evaluate(tau)) {
    pending_input_ = x_;
    pending_hidden_ = hidden_;
    have_pending_ = true;
  }
  pending_tau_ref_ = tau;
}

// Samples from .. out.size() - 1 (from >= 1): the robot presumed on the reference, driven by
// the previous tau_ref. In the increment form each increment of the window is encoded once:
// sample n's before and desired increments are sample n - 1's desired and after, kept in
// last_desired_ and last_after_ (from the last call, when it is continued at from > 1).
void NeuralFeedforward::later_samples(std::span<const Pose> ref, std::size_t from,
                                      std::span<Torques> out) noexcept {
  for (std::size_t n = from; n < out.size(); ++n) {
    if (n + 2 >= ref.size()) {  // the window is too short: hold
      out[n] = out[n - 1];
      continue;
    }
    if (model_.inputs == FeedforwardInputs::Increment) {
      const Eigen::Vector3d before = n == 1 ? plant::arc_increment(ref[0], ref[1]) : last_desired_;
      last_desired_ = n == 1 ? plant::arc_increment(ref[1], ref[2]) : last_after_;
      last_after_ = plant::arc_increment(ref[n + 1], ref[n + 2]);
      increment_feedforward_input(before, last_desired_, last_after_, x_raw_);
    } else {
      feedforward_input(model_.inputs, ref[n - 1], ref[n], ref[n + 1], ref[n + 2], out[n - 1],
                        x_raw_);
    }
    evaluate(out[n]);
  }
}

// Kept for the next call when it can serve it: every sample had a full window and came out
// finite, and there is a sample between the present and the last (increment form; in the
// paper's form each sample depends on sample k through tau_ref). Only the poses a shifted
// window would share are kept: ref[1 ..].
void NeuralFeedforward::remember_window(std::span<const Pose> ref,
                                        std::span<const Torques> out) noexcept {
  const std::size_t samples = out.size();
  cached_samples_ = 0;
  if (model_.inputs != FeedforwardInputs::Increment || status_ != Status::Ok || samples < 3 ||
      samples > kCachedSamples || samples + 2 > ref.size()) {
    return;
  }
  std::copy_n(ref.begin() + 1, samples + 1, cached_reference_.begin());
  std::copy_n(out.begin(), samples, cached_torques_.begin());
  cached_adaptation_steps_ = adaptation_steps_;
  cached_samples_ = samples;
}

bool NeuralFeedforward::window_is_shifted(std::span<const Pose> reference,
                                          std::size_t samples) const noexcept {
  if (samples != cached_samples_ || samples + 2 > reference.size() ||
      cached_adaptation_steps_ != adaptation_steps_) {
    return false;
  }
  // Exactly equal values (so NaNs never match).
  for (std::size_t j = 0; j <= samples; ++j) {
    if ((reference[j].array() != cached_reference_[j].array()).any()) return false;
  }
  return true;
}

void NeuralFeedforward::adapt(const ControlInput& input, const Torques& applied) noexcept {
  const bool finite = input.measured_pose.allFinite() && applied.allFinite() &&
                      !input.reference.empty() && input.reference[0].allFinite();
  // Eqs. 24-33 for the one pattern of sample k-1, normalised: e(k) through J = dq(k)/dtau(k-1).
  if (settings_.adapt && predictor_ && have_adaptable_ && finite) {
    const Pose e = pose_error(input.reference[0], input.measured_pose);
    const Eigen::Vector3d w(1.0, 1.0, settings_.theta_weight);
    // Rows of d tau / d weights, one backward pass per wheel.
    for (Eigen::Index i = 0; i < 2; ++i) {
      output_.setZero();
      output_[i] = model_.scaling.output_scale[i];
      gradient_.setZero();
      model_.network.backward(adaptable_input_, adaptable_hidden_, output_, d_input_, gradient_);
      d_tau_d_weights_.row(i) = gradient_.transpose();
    }
    const Eigen::Matrix3d weight = w.asDiagonal();
    const Torques d_tau = adaptable_jacobian_.transpose() * (weight * e);  // G^T W e / T^T
    const Eigen::Matrix2d jwj = adaptable_jacobian_.transpose() * weight * adaptable_jacobian_;
    Eigen::Matrix2d gram;
    gram.noalias() = d_tau_d_weights_ * d_tau_d_weights_.transpose();
    const double norm2 = (jwj * gram).trace();  // |W^1/2 G|_F^2
    gradient_.noalias() = d_tau_d_weights_.transpose() * d_tau;
    gradient_ *= settings_.adaptation_gain / (norm2 + 1e-12);
    const double step = gradient_.norm();
    if (std::isfinite(step) && step > 0.0) {
      if (step > settings_.max_step) gradient_ *= settings_.max_step / step;
      model_.network.mutable_parameters() += gradient_;
      ++adaptation_steps_;
    }
  }
  have_adaptable_ = false;
  Record& slot = record();
  ++calls_;
  if (!finite) return;  // keep the slot's older record

  // The record of sample k for the call m on.
  slot.reference = input.reference[0];
  slot.measured = input.measured_pose;
  slot.tau_ref = pending_tau_ref_.allFinite() ? pending_tau_ref_ : Torques::Zero();
  slot.valid = true;
  if (settings_.adapt && predictor_ && have_pending_) {
    predictor_->current_state(z_);
    predictor_->step(z_, applied, z_next_, nullptr, &d_next_d_tau_);
    adaptable_jacobian_ = d_next_d_tau_.topRows<3>();
    if (adaptable_jacobian_.allFinite()) {
      adaptable_input_ = pending_input_;
      adaptable_hidden_ = pending_hidden_;
      have_adaptable_ = true;
    }
  }
  have_pending_ = false;
}

}  // namespace anpc::control
