#include "anpc/control/neural_feedforward.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include "anpc/ident/identifier.hpp"
#include "anpc/ident/model.hpp"
#include "anpc/trajectory/trajectory.hpp"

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
  constexpr auto arc = ident::IncrementCoordinates::Arc;
  if (form == FeedforwardInputs::Increment) {
    increment_feedforward_input(ident::encode_increment(arc, previous, present),
                                ident::encode_increment(arc, present, desired_next),
                                ident::encode_increment(arc, desired_next, desired_after), x);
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
}

void NeuralFeedforward::reset(const Pose& initial) {
  have_previous_ = have_pending_ = have_adaptable_ = false;
  previous_reference_ = initial;
  previous_measured_ = initial;
  previous_tau_ref_.setZero();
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
  Pose previous;
  if (have_previous_) {
    previous = measured ? previous_measured_ : previous_reference_;
  } else if (measured) {
    previous = present;  // at rest after a reset
  } else {
    // One sample back along the reference's present increment: steady motion.
    previous = ref[0] - (ref[1] - ref[0]);
  }
  const Torques tau_prev = measured ? input.last_applied : previous_tau_ref_;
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
  constexpr auto arc = ident::IncrementCoordinates::Arc;
  for (std::size_t n = from; n < out.size(); ++n) {
    if (n + 2 >= ref.size()) {  // the window is too short: hold
      out[n] = out[n - 1];
      continue;
    }
    if (model_.inputs == FeedforwardInputs::Increment) {
      const Eigen::Vector3d before =
          n == 1 ? ident::encode_increment(arc, ref[0], ref[1]) : last_desired_;
      last_desired_ = n == 1 ? ident::encode_increment(arc, ref[1], ref[2]) : last_after_;
      last_after_ = ident::encode_increment(arc, ref[n + 1], ref[n + 2]);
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
  if (!finite) return;  // keep the previous sample's record

  // The record of sample k for the next call.
  previous_reference_ = input.reference[0];
  previous_measured_ = input.measured_pose;
  previous_tau_ref_ = pending_tau_ref_.allFinite() ? pending_tau_ref_ : Torques::Zero();
  have_previous_ = true;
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

// ---- Training data -------------------------------------------------------------------------

void FeedforwardTrainingSettings::validate() const {
  auto positive = [](double v, const char* what) {
    if (!(std::isfinite(v) && v > 0.0)) {
      throw std::invalid_argument(std::string("feedforward training: ") + what +
                                  " must be finite and > 0");
    }
  };
  if (hidden < 1) throw std::invalid_argument("feedforward training: hidden must be >= 1");
  if (references < 1 || samples_per_reference < 1) {
    throw std::invalid_argument(
        "feedforward training: references and samples_per_reference must be >= 1");
  }
  positive(min_speed_mps, "min_speed_mps");
  positive(max_turn_rate_radps, "max_turn_rate_radps");
  positive(torque_scale_Nm, "torque_scale_Nm");
  positive(learning_rate, "learning_rate");
  positive(final_learning_rate, "final_learning_rate");
  positive(gradient_clip, "gradient_clip");
  if (!(std::isfinite(max_speed_mps) && max_speed_mps >= min_speed_mps)) {
    throw std::invalid_argument("feedforward training: max_speed_mps must be >= min_speed_mps");
  }
  if (!(std::isfinite(theta_weight) && theta_weight >= 0.0) ||
      !(std::isfinite(torque_rate_weight) && torque_rate_weight >= 0.0)) {
    throw std::invalid_argument(
        "feedforward training: theta_weight and torque_rate_weight must be finite and >= 0");
  }
  if (epochs < 0) throw std::invalid_argument("feedforward training: epochs must be >= 0");
  if (validation_every < 1) {
    throw std::invalid_argument("feedforward training: validation_every must be >= 1");
  }
}

namespace {

constexpr double kPi = std::numbers::pi;

// Largest speed and turn rate of a trajectory over [t0, t0 + duration], by fine differences.
Eigen::Vector2d peak_rates(const trajectory::Trajectory& t, double t0, double duration) {
  constexpr int kSteps = 400;
  const double dt = duration / kSteps;
  double speed = 0.0, turn = 0.0;
  Pose a = t.pose(t0);
  for (int i = 1; i <= kSteps; ++i) {
    const Pose b = t.pose(t0 + i * dt);
    speed = std::max(speed, (b - a).head<2>().norm() / dt);
    turn = std::max(turn, std::abs(b.z() - a.z()) / dt);
    a = b;
  }
  return {speed, turn};
}

}  // namespace

FeedforwardTrainingData generate_feedforward_references(const FeedforwardTrainingSettings& settings,
                                                        double sample_time_s, std::uint64_t seed) {
  settings.validate();
  if (!(sample_time_s > 0.0)) {
    throw std::invalid_argument("feedforward training: sample_time_s must be > 0");
  }
  std::mt19937_64 rng(seed);
  auto uniform = [&rng](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  // The working region of the identification data (READING.md sec. 7).
  constexpr double kXMin = -0.3, kXMax = 1.8, kYMin = -1.2, kYMax = 1.2;
  const int samples = settings.samples_per_reference;
  const double duration = (samples + 2) * sample_time_s;
  FeedforwardTrainingData data;
  data.references.reserve(static_cast<std::size_t>(settings.references));
  for (int m = 0; m < settings.references; ++m) {
    const int kind = m % 3;  // lemniscates, circles and lines in turn
    const double speed = uniform(settings.min_speed_mps, settings.max_speed_mps);
    std::unique_ptr<trajectory::Trajectory> t;
    double t0 = 0.0;
    if (kind == 0) {
      trajectory::LemniscateSettings s;
      s.amplitude_x_m = uniform(0.2, 1.0);
      s.amplitude_y_m = uniform(0.2, 1.2);
      s.center_x_m = uniform(kXMin + s.amplitude_x_m, kXMax - s.amplitude_x_m + 0.3);
      s.center_y_m = uniform(kYMin + s.amplitude_y_m * 0.5, kYMax - s.amplitude_y_m * 0.5);
      // Peak speed w sqrt(ax^2 + 4 ay^2) at t = 0.
      const double w = speed / std::hypot(s.amplitude_x_m, 2.0 * s.amplitude_y_m);
      s.period_s = 2.0 * kPi / w;
      t = std::make_unique<trajectory::Lemniscate>(s);
      t0 = uniform(0.0, s.period_s);
    } else if (kind == 1) {
      trajectory::CircleSettings s;
      s.radius_m = std::max(uniform(0.2, 1.2), speed / settings.max_turn_rate_radps);
      s.center_x_m = uniform(kXMin, kXMax);
      s.center_y_m = uniform(kYMin, kYMax);
      s.period_s = 2.0 * kPi * s.radius_m / speed;
      s.phase_rad = uniform(-kPi, kPi);
      t = std::make_unique<trajectory::Circle>(s);
    } else {
      trajectory::LineSettings s;
      s.speed_mps = speed;
      s.heading_rad = uniform(-kPi, kPi);
      s.start_x_m = uniform(kXMin, kXMax);
      s.start_y_m = uniform(kYMin, kYMax);
      t = std::make_unique<trajectory::Line>(s);
    }
    // A smooth time warp varies the speed along the path by up to +/- `warp` (ds/dt > 0), so
    // that lines and circles also accelerate; the clock is slowed until the peak speed and turn
    // rate are within the limits.
    const double warp = uniform(0.0, 0.6);
    const double warp_period = uniform(8.0, 30.0);
    const double warp_phase = uniform(0.0, 2.0 * kPi);
    const bool mirror = uniform(0.0, 1.0) < 0.5;
    const Eigen::Vector2d peak = peak_rates(*t, t0, duration * 2.0);
    double slow = std::max({1.0, peak.x() * (1.0 + warp) / settings.max_speed_mps,
                            peak.y() * (1.0 + warp) / settings.max_turn_rate_radps});
    const double mirror_y = mirror ? 2.0 * t->pose(t0).y() : 0.0;
    std::vector<Pose> poses(static_cast<std::size_t>(samples) + 3);
    for (int i = 0; i < samples + 3; ++i) {
      const double tau = (i - 1) * sample_time_s;
      const double a = 2.0 * kPi / warp_period;
      const double s = tau + warp / a * (std::sin(a * tau + warp_phase) - std::sin(warp_phase));
      Pose p = t->pose(t0 + s / slow);
      if (mirror) p = Pose(p.x(), mirror_y - p.y(), -p.z());
      poses[static_cast<std::size_t>(i)] = p;
    }
    data.references.push_back(std::move(poses));
  }
  return data;
}

FeedforwardScaling feedforward_scaling(const FeedforwardTrainingData& data,
                                       FeedforwardInputs inputs, double torque_scale_Nm) {
  FeedforwardScaling sc;
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(kFeedforwardInputs);
  Eigen::VectorXd sum2 = sum;
  double count = 0.0;
  Eigen::VectorXd x(kFeedforwardInputs);
  for (const auto& r : data.references) {
    for (std::size_t k = 1; k + 2 < r.size(); ++k) {
      feedforward_input(inputs, r[k - 1], r[k], r[k + 1], r[k + 2], Torques::Zero(), x);
      sum += x;
      sum2 += x.cwiseAbs2();
      count += 1.0;
    }
  }
  if (count < 1.0) throw std::invalid_argument("feedforward training: no samples");
  const Eigen::VectorXd mean = sum / count;
  const Eigen::VectorXd rms = (sum2 / count).cwiseSqrt();
  if (inputs == FeedforwardInputs::Increment) {
    // Zero offsets (the inverse is odd in the increments); one scale for both position
    // components of an increment, so that a lateral offset is seen at its true size.
    auto floor = [](double v) { return std::max(v, 1e-6); };
    const double position = floor(std::hypot(rms[0], rms[1]));
    const double change = floor(std::hypot(rms[3], rms[4]));
    sc.input_offset.setZero();
    sc.input_scale << position, position, floor(rms[2]), change, change, floor(rms[5]),
        floor(rms[6]), floor(rms[7]);
  } else {
    const Eigen::VectorXd std_dev = (sum2 / count - mean.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
    sc.input_offset = mean;
    for (Eigen::Index i = 0; i < 6; ++i) sc.input_scale[i] = std::max(std_dev[i], 1e-6);
    sc.input_offset.tail<2>().setZero();
    sc.input_scale.tail<2>().setConstant(torque_scale_Nm);
  }
  sc.output_offset.setZero();
  sc.output_scale.setConstant(torque_scale_Nm);
  return sc;
}

// ---- Loss and gradient (eqs. 23-33 through the identifier, and through time) ---------------

double feedforward_loss(const ident::PostureIdentifier& identifier, const FeedforwardModel& model,
                        const FeedforwardTrainingData& data,
                        const FeedforwardTrainingSettings& settings,
                        Eigen::VectorXd* d_loss_d_parameters) {
  const nn::Mlp& net = model.network;
  const FeedforwardScaling& sc = model.scaling;
  const ident::IdentifierModel& im = identifier.model();
  const int nz = identifier.state_size();
  const int io = identifier.increment_offset();  // -1 in the paper form
  const Eigen::Index nh = net.hidden();
  const bool gradient = d_loss_d_parameters != nullptr;
  const double w_theta = settings.theta_weight, w_rate = settings.torque_rate_weight;

  double count = 0.0;
  for (const auto& r : data.references) {
    if (r.size() >= 4) count += static_cast<double>(r.size() - 3);
  }
  if (count < 1.0) throw std::invalid_argument("feedforward loss: no samples");
  if (gradient) {
    d_loss_d_parameters->setZero(net.parameter_count());
  }

  Eigen::VectorXd z(nz), z_next(nz), x_raw(kFeedforwardInputs), output(2);
  Eigen::MatrixXd a(nz, nz), b(nz, 2);
  // Per-sample record for the backward sweep (one reference at a time).
  std::vector<Eigen::MatrixXd> as, bs;
  Eigen::MatrixXd xs, hs, taus, d_pose;
  Eigen::VectorXd adjoint(nz), v(nz), d_input(kFeedforwardInputs);
  double loss = 0.0;

  for (const auto& r : data.references) {
    if (r.size() < 4) continue;
    const int samples = static_cast<int>(r.size()) - 3;
    if (gradient) {
      as.resize(static_cast<std::size_t>(samples), Eigen::MatrixXd(nz, nz));
      bs.resize(static_cast<std::size_t>(samples), Eigen::MatrixXd(nz, 2));
      xs.resize(kFeedforwardInputs, samples);
      hs.resize(nh, samples);
      taus.resize(2, samples + 1);  // column i + 1 holds tau of step i; column 0 is tau(k-1) = 0
      d_pose.resize(3, samples);
    }
    // The robot presumed on the reference at its start, in steady motion, the context empty.
    z.setZero();
    z.head<3>() = r[1];
    if (io >= 0) z.segment<3>(io) = ident::encode_increment(im.coordinates, r[0], r[1]);
    Torques tau_prev = Torques::Zero();
    if (gradient) taus.col(0).setZero();
    for (int i = 0; i < samples; ++i) {
      const std::size_t k = static_cast<std::size_t>(i) + 1;
      feedforward_input(model.inputs, r[k - 1], r[k], r[k + 1], r[k + 2], tau_prev, x_raw);
      const Eigen::VectorXd x = (x_raw - sc.input_offset).cwiseQuotient(sc.input_scale);
      Eigen::VectorXd h(nh);
      net.forward(x, h, output);
      const Torques tau = sc.output_offset + sc.output_scale.cwiseProduct(output);
      identifier.step(z, tau, z_next, gradient ? &a : nullptr, gradient ? &b : nullptr);
      // Eq. 27: the error in the robot frame of the prediction; its norm is the world one.
      const Pose e = pose_error_robot_frame(r[k + 1], z_next.head<3>());
      loss += 0.5 * (e.x() * e.x() + e.y() * e.y() + w_theta * e.z() * e.z()) +
              0.5 * w_rate * (tau - tau_prev).squaredNorm();
      if (gradient) {
        const std::size_t si = static_cast<std::size_t>(i);
        as[si] = a;
        bs[si] = b;
        xs.col(i) = x;
        hs.col(i) = h;
        taus.col(i + 1) = tau;
        // d(1/2 |q_r - q_m|^2_W)/dq_m in the world frame (the rotation of eq. 27 drops out).
        const Pose ew = pose_error(r[k + 1], z_next.head<3>());
        d_pose.col(i) = -Eigen::Vector3d(ew.x(), ew.y(), w_theta * ew.z());
      }
      // Series-parallel along the reference: its pose and increment, the rollout's torques and
      // context.
      z = z_next;
      z.head<3>() = r[k + 1];
      if (io >= 0) z.segment<3>(io) = ident::encode_increment(im.coordinates, r[k], r[k + 1]);
      tau_prev = tau;
    }
    if (!gradient) continue;

    // Backward through the samples. `adjoint` is dL/dz(k+1) on the carried entries (the
    // previous torques and the context; the pose and the increment are the reference's).
    adjoint.setZero();
    Torques d_tau_from_later = Torques::Zero();  // dL/dtau(k) through the MLP input at k+1
    for (int i = samples - 1; i >= 0; --i) {
      const std::size_t si = static_cast<std::size_t>(i);
      v = adjoint;
      v.head<3>() += d_pose.col(i) / count;
      const Torques rate = w_rate * (taus.col(i + 1) - taus.col(i)) / count;
      const Torques d_tau = bs[si].transpose() * v + d_tau_from_later + rate;  // eqs. 25, 28-29
      const Torques d_output = d_tau.cwiseProduct(sc.output_scale);
      net.backward(xs.col(i), hs.col(i), d_output, d_input, *d_loss_d_parameters);  // 24-33
      d_tau_from_later = -rate;
      if (model.inputs == FeedforwardInputs::Paper) {  // tau(k-1) is an input
        d_tau_from_later +=
            d_input.segment<2>(kFeedforwardPreviousTorque)
                .cwiseQuotient(sc.input_scale.segment<2>(kFeedforwardPreviousTorque));
      }
      adjoint.noalias() = as[si].transpose() * v;
      adjoint.head<3>().setZero();
      if (io >= 0) adjoint.segment<3>(io).setZero();
    }
  }
  return loss / count;
}

// ---- Training ------------------------------------------------------------------------------

FeedforwardTrainingResult train_feedforward(const ident::PostureIdentifier& identifier,
                                            const FeedforwardTrainingSettings& settings,
                                            const FeedforwardProgressCallback& progress) {
  settings.validate();
  const auto start = std::chrono::steady_clock::now();
  const double ts = identifier.model().sample_time_s;
  const FeedforwardTrainingData training =
      generate_feedforward_references(settings, ts, settings.seed);
  const FeedforwardTrainingData validation =
      generate_feedforward_references(settings, ts, settings.seed ^ 0x9e3779b97f4a7c15ULL);

  FeedforwardModel model;
  model.inputs = settings.inputs;
  model.sample_time_s = ts;
  model.network =
      nn::Mlp(nn::MlpTopology{kFeedforwardInputs, settings.hidden, 2, settings.direct_input_output},
              settings.seed);
  // Start near tau_ref = 0 (no feedforward): a small output layer.
  model.network.W() *= 0.1;
  model.scaling = feedforward_scaling(training, settings.inputs, settings.torque_scale_Nm);
  model.validate();

  FeedforwardTrainingResult result;
  const Eigen::Index np = model.network.parameter_count();
  Eigen::VectorXd gradient(np), m = Eigen::VectorXd::Zero(np), s = Eigen::VectorXd::Zero(np);
  Eigen::VectorXd best = model.network.parameters();
  result.initial_validation_loss = feedforward_loss(identifier, model, validation, settings);
  double best_validation = result.initial_validation_loss;
  constexpr double kBeta1 = 0.9, kBeta2 = 0.999, kEpsilon = 1e-12;
  const double decay = settings.epochs > 1
                           ? std::pow(settings.final_learning_rate / settings.learning_rate,
                                      1.0 / (settings.epochs - 1))
                           : 1.0;
  double rate = settings.learning_rate;
  double loss = 0.0;
  for (int epoch = 1; epoch <= settings.epochs; ++epoch) {
    loss = feedforward_loss(identifier, model, training, settings, &gradient);
    if (epoch == 1) result.initial_loss = loss;
    if (!std::isfinite(loss) || !gradient.allFinite()) break;
    const double norm = gradient.norm();
    if (norm > settings.gradient_clip) gradient *= settings.gradient_clip / norm;
    m = kBeta1 * m + (1.0 - kBeta1) * gradient;
    s = kBeta2 * s + (1.0 - kBeta2) * gradient.cwiseAbs2();
    const double c1 = 1.0 - std::pow(kBeta1, epoch), c2 = 1.0 - std::pow(kBeta2, epoch);
    model.network.mutable_parameters().array() -=
        rate * (m.array() / c1) / ((s.array() / c2).sqrt() + kEpsilon);
    rate *= decay;
    result.epochs = epoch;
    if (epoch % settings.validation_every == 0 || epoch == settings.epochs) {
      const double vl = feedforward_loss(identifier, model, validation, settings);
      if (std::isfinite(vl) && vl < best_validation) {
        best_validation = vl;
        best = model.network.parameters();
      }
      if (progress) progress({epoch, settings.epochs, loss, vl});
    }
  }
  model.network.set_parameters(best);
  result.validation_loss = best_validation;
  result.final_loss = feedforward_loss(identifier, model, training, settings);
  if (settings.epochs == 0) result.initial_loss = result.final_loss;
  result.model = std::move(model);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace anpc::control
