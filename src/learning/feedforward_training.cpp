#include "anpc/learning/feedforward_training.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include "anpc/ident/data.hpp"
#include "anpc/ident/model.hpp"
#include "anpc/training/training.hpp"
#include "anpc/trajectory/trajectory.hpp"

namespace anpc::learning {

using control::FeedforwardInputs;
using control::FeedforwardModel;
using control::FeedforwardScaling;
using control::kFeedforwardInputs;
using control::kFeedforwardPreviousTorque;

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

// The validation motions' seed stream (training::validation_seed).
constexpr std::uint64_t kValidationStream = 0x9e3779b97f4a7c15ULL;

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
  // The working region of the identification data.
  const ident::ExcitationSettings region;
  const double x_min = region.x_min_m, x_max = region.x_max_m;
  const double y_min = region.y_min_m, y_max = region.y_max_m;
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
      s.center_x_m = uniform(x_min + s.amplitude_x_m, x_max - s.amplitude_x_m + 0.3);
      s.center_y_m = uniform(y_min + s.amplitude_y_m * 0.5, y_max - s.amplitude_y_m * 0.5);
      // Peak speed w sqrt(ax^2 + 4 ay^2) at t = 0.
      const double w = speed / std::hypot(s.amplitude_x_m, 2.0 * s.amplitude_y_m);
      s.period_s = 2.0 * kPi / w;
      t = std::make_unique<trajectory::Lemniscate>(s);
      t0 = uniform(0.0, s.period_s);
    } else if (kind == 1) {
      trajectory::CircleSettings s;
      s.radius_m = std::max(uniform(0.2, 1.2), speed / settings.max_turn_rate_radps);
      s.center_x_m = uniform(x_min, x_max);
      s.center_y_m = uniform(y_min, y_max);
      s.period_s = 2.0 * kPi * s.radius_m / speed;
      s.phase_rad = uniform(-kPi, kPi);
      t = std::make_unique<trajectory::Circle>(s);
    } else {
      trajectory::LineSettings s;
      s.speed_mps = speed;
      s.heading_rad = uniform(-kPi, kPi);
      s.start_x_m = uniform(x_min, x_max);
      s.start_y_m = uniform(y_min, y_max);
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
      control::feedforward_input(inputs, r[k - 1], r[k], r[k + 1], r[k + 2], Torques::Zero(), x);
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
      control::feedforward_input(model.inputs, r[k - 1], r[k], r[k + 1], r[k + 2], tau_prev, x_raw);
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
  const FeedforwardTrainingData training_set =
      generate_feedforward_references(settings, ts, settings.seed);
  const FeedforwardTrainingData validation_set = generate_feedforward_references(
      settings, ts, training::validation_seed(settings.seed, kValidationStream));

  FeedforwardModel model;
  model.inputs = settings.inputs;
  model.sample_time_s = ts;
  model.network =
      nn::Mlp(nn::MlpTopology{kFeedforwardInputs, settings.hidden, 2, settings.direct_input_output},
              settings.seed);
  // Start near tau_ref = 0 (no feedforward): a small output layer.
  model.network.W() *= 0.1;
  model.scaling = feedforward_scaling(training_set, settings.inputs, settings.torque_scale_Nm);
  model.validate();

  training::DescentSettings d;
  d.method = training::Method::Adam;
  d.epochs = settings.epochs;
  d.learning_rate = {settings.learning_rate, settings.final_learning_rate,
                     training::GeometricSchedule::Arithmetic::Product};
  d.gradient_clip = settings.gradient_clip;
  d.validation_every = settings.validation_every;
  const training::DescentResult r = training::descend(
      model.network.mutable_parameters(),
      [&](Eigen::VectorXd* gradient) {
        return feedforward_loss(identifier, model, training_set, settings, gradient);
      },
      [&] { return feedforward_loss(identifier, model, validation_set, settings); }, d,
      [&](const training::DescentProgress& p) {
        if (progress) progress({p.epoch, p.epochs, p.training_loss, p.validation_loss});
      });

  FeedforwardTrainingResult result;
  result.initial_loss = settings.epochs == 0 ? r.final_loss : r.first_loss;
  result.final_loss = r.final_loss;
  result.initial_validation_loss = r.initial_validation_loss;
  result.validation_loss = r.best_validation_loss;
  result.epochs = r.epochs;
  result.model = std::move(model);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace anpc::learning
