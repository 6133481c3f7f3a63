#include "anpc/ident/data.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

#include "anpc/control/nominal_predictor.hpp"
#include "anpc/estimation/smoother.hpp"
#include "anpc/excitation/prbs.hpp"

namespace anpc::ident {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("identification data: " + what);
}

// Uniform in [lo, hi] from the raw 64-bit draws, the same on every standard library.
double uniform(std::mt19937_64& rng, double lo, double hi) {
  const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return lo + (hi - lo) * u;
}

struct Waypoint {
  double x, y, speed;
};

Waypoint draw_waypoint(std::mt19937_64& rng, const ExcitationSettings& e) {
  const double x = uniform(rng, e.x_min_m, e.x_max_m);
  const double y = uniform(rng, e.y_min_m, e.y_max_m);
  return {x, y, uniform(rng, e.speed_min_mps, e.speed_max_mps)};
}

// The weak waypoint feedback, as (sum, difference) torques [N m].
Eigen::Vector2d feedback_torques(const ExcitationSettings& e, const plant::Parameters& p,
                                 const PlantState& s, const Waypoint& w) {
  const double bearing = std::atan2(w.y - s.y_m, w.x - s.x_m);
  const double heading_error = wrap_angle(bearing - s.theta_rad);
  // Slow down while facing away, so that the robot turns towards the waypoint first.
  const double speed = w.speed * std::max(0.0, std::cos(heading_error));
  const double omega_desired = std::clamp(e.heading_gain_per_s * heading_error,
                                          -e.max_turn_rate_radps, e.max_turn_rate_radps);
  const double v_dot = e.speed_gain_per_s * (speed - s.v_mps);
  const double omega_dot = e.turn_rate_gain_per_s * (omega_desired - s.omega_radps);
  return {v_dot / p.linear_gain(), omega_dot / p.angular_gain()};
}

Torques wheel_torques(const Eigen::Vector2d& sum_difference) {
  // sum = tau_L + tau_R, difference = tau_L - tau_R.
  return {0.5 * (sum_difference[0] - sum_difference[1]),
          0.5 * (sum_difference[0] + sum_difference[1])};
}

}  // namespace

void ExcitationSettings::validate() const {
  require(std::isfinite(sum_amplitude_Nm) && sum_amplitude_Nm >= 0.0,
          "sum_amplitude_Nm must be finite and >= 0");
  require(std::isfinite(difference_amplitude_Nm) && difference_amplitude_Nm >= 0.0,
          "difference_amplitude_Nm must be finite and >= 0");
  require(switch_probability > 0.0 && switch_probability <= 1.0,
          "switch_probability must be in (0, 1]");
  require(min_hold_samples >= 1, "min_hold_samples must be >= 1");
  require(std::isfinite(x_min_m) && std::isfinite(x_max_m) && x_min_m < x_max_m,
          "x_min_m < x_max_m expected");
  require(std::isfinite(y_min_m) && std::isfinite(y_max_m) && y_min_m < y_max_m,
          "y_min_m < y_max_m expected");
  require(std::isfinite(speed_min_mps) && std::isfinite(speed_max_mps) &&
              speed_min_mps <= speed_max_mps,
          "speed_min_mps <= speed_max_mps expected");
  require(waypoint_reached_m > 0.0, "waypoint_reached_m must be > 0");
  for (double g :
       {speed_gain_per_s, heading_gain_per_s, turn_rate_gain_per_s, max_turn_rate_radps}) {
    require(std::isfinite(g) && g >= 0.0, "feedback gains must be finite and >= 0");
  }
}

ExcitationSettings ExcitationSettings::for_robot(const plant::Parameters& nominal,
                                                 const plant::TorqueLimits& limits) const {
  ExcitationSettings e = *this;
  const plant::Parameters catalogue;
  if (nominal != catalogue) {
    e.sum_amplitude_Nm *= catalogue.linear_gain() / nominal.linear_gain();
    e.difference_amplitude_Nm *= catalogue.angular_gain() / nominal.angular_gain();
  }
  // A wheel's PRBS torque is at most (sum + difference) / 2.
  constexpr double kShareOfLimit = 0.6;
  const double limit = std::min(limits.max_abs_right_Nm, limits.max_abs_left_Nm);
  const double peak = 0.5 * (e.sum_amplitude_Nm + e.difference_amplitude_Nm);
  if (peak > kShareOfLimit * limit) {
    const double scale = kShareOfLimit * limit / peak;
    e.sum_amplitude_Nm *= scale;
    e.difference_amplitude_Nm *= scale;
  }
  return e;
}

void DataSettings::validate() const {
  require(samples >= 2, "samples must be >= 2, got " + std::to_string(samples));
  require(std::isfinite(sample_time_s) && sample_time_s > 0.0, "sample_time_s must be > 0");
  require(initial_pose.allFinite(), "initial_pose must be finite");
  excitation.validate();
  sensor.validate();
}

IdentificationData IdentificationData::head(int n) const {
  if (n < 1 || n > samples()) {
    throw std::invalid_argument("IdentificationData::head: " + std::to_string(n) +
                                " samples requested, the set has " + std::to_string(samples()));
  }
  const auto m = static_cast<std::size_t>(n);
  IdentificationData d;
  d.sample_time_s = sample_time_s;
  d.time_s.assign(time_s.begin(), time_s.begin() + static_cast<long>(m + 1));
  // Data learnt from a log or arrays have no true states.
  if (!state.empty()) d.state.assign(state.begin(), state.begin() + static_cast<long>(m + 1));
  d.measured.assign(measured.begin(), measured.begin() + static_cast<long>(m + 1));
  if (!wheel_speeds.empty()) {
    d.wheel_speeds.assign(wheel_speeds.begin(), wheel_speeds.begin() + static_cast<long>(m + 1));
  }
  d.torque.assign(torque.begin(), torque.begin() + static_cast<long>(m));
  // Data from outside (a log, arrays) have no excitation apart from the torques.
  if (!excitation.empty()) {
    d.excitation.assign(excitation.begin(), excitation.begin() + static_cast<long>(m));
  }
  d.robot = robot;
  d.engine = engine;
  return d;
}

IdentificationData generate_data(const DataSettings& settings) {
  settings.validate();
  const ExcitationSettings& e = settings.excitation;
  const std::unique_ptr<plant::Plant> plant = plant::make_plant(settings.robot, settings.engine);
  plant::Plant& robot = *plant;
  const Pose& q0 = settings.initial_pose;
  robot.reset({q0.x(), q0.y(), q0.z(), 0.0, 0.0}, 0.0);

  excitation::PrbsSettings prbs_settings;
  prbs_settings.sample_time_s = settings.sample_time_s;
  prbs_settings.amplitude_Nm = {e.sum_amplitude_Nm, e.difference_amplitude_Nm};
  prbs_settings.switch_probability = e.switch_probability;
  prbs_settings.min_hold_samples = e.min_hold_samples;
  prbs_settings.seed = settings.seed;
  excitation::Prbs prbs(prbs_settings);

  plant::SensorSettings sensor_settings = settings.sensor;
  sensor_settings.seed = settings.seed * 0x9E3779B97F4A7C15ULL + 17;
  plant::PoseSensor sensor(sensor_settings);
  sensor.reset(robot.state());

  // The waypoint feedback is a controller like the others: it sees the sensor's measurements
  // through a state estimator on the catalogue robot (the EKF when the pose is not ideal; else
  // the measured pose and the velocity of the last two poses, exact on the undisturbed plant).
  control::NominalPredictor model(
      control::NominalPredictor::Settings{settings.nominal, settings.sample_time_s, 2});
  estimation::StateEstimator estimator(
      estimation::EstimatorSettings::from_sensor(sensor_settings, settings.sample_time_s,
                                                 settings.nominal),
      model);
  estimator.reset(q0);
  Torques applied = Torques::Zero();

  std::mt19937_64 rng(settings.seed ^ 0xC0FFEEULL);
  Waypoint waypoint = draw_waypoint(rng, e);

  const auto n = static_cast<std::size_t>(settings.samples);
  IdentificationData d;
  d.sample_time_s = settings.sample_time_s;
  d.robot = settings.robot;
  d.engine = settings.engine;
  d.time_s.reserve(n + 1);
  d.state.reserve(n + 1);
  d.measured.reserve(n + 1);
  d.torque.reserve(n);
  d.excitation.reserve(n);
  for (std::size_t k = 0;; ++k) {
    const PlantState s = robot.state();
    d.time_s.push_back(robot.time_s());
    d.state.push_back(s);
    const plant::Measurement m = sensor.measure(s, k == 0 ? 0.0 : settings.sample_time_s);
    d.measured.push_back(m.pose);
    if (m.has_wheel_speeds) d.wheel_speeds.push_back(m.wheel_speeds_radps);
    if (k == n) break;
    (void)estimator.update(m, applied);
    const Eigen::VectorXd& z = estimator.state();
    PlantState seen;
    seen.x_m = z[0];
    seen.y_m = z[1];
    seen.theta_rad = z[2];
    seen.v_mps = z[3];
    seen.omega_radps = z[4];
    while (std::hypot(waypoint.x - seen.x_m, waypoint.y - seen.y_m) < e.waypoint_reached_m) {
      waypoint = draw_waypoint(rng, e);
    }
    const Eigen::Vector2d excitation_sd = prbs.value(k);
    const Eigen::Vector2d feedback_sd = feedback_torques(e, settings.nominal, seen, waypoint);
    d.excitation.push_back(wheel_torques(excitation_sd));
    applied = robot.step(wheel_torques(excitation_sd + feedback_sd), settings.sample_time_s);
    d.torque.push_back(applied);
  }
  return d;
}

IdentificationData condition_for_learning(const IdentificationData& data,
                                          const plant::SensorSettings& sensor,
                                          const estimation::EstimatorSettings& estimator) {
  if (sensor.ideal_pose()) return data;
  const auto delay = static_cast<std::size_t>(sensor.delay_samples);
  const std::size_t n = static_cast<std::size_t>(data.samples());
  require(n > delay + 1, "the set is shorter than the sensor's delay");
  // Pose k + delay is the pose of sample k.
  IdentificationData d = data.head(static_cast<int>(n - delay));
  for (std::size_t k = 0; k + delay <= n; ++k) d.measured[k] = data.measured[k + delay];
  const bool noisy = sensor.noise_std_position_m > 0.0 || sensor.noise_std_heading_rad > 0.0 ||
                     sensor.dropout_probability > 0.0;
  if (!noisy) return d;
  control::NominalPredictor model(
      control::NominalPredictor::Settings{estimator.nominal, data.sample_time_s, 2});
  estimation::EstimatorSettings settings = estimator;
  settings.sample_time_s = data.sample_time_s;
  // The first pose is the start, where the robot waits at rest while the sensor repeats it for
  // the delay; a lost one is replaced by one of those repeats, else by the next that arrived.
  const auto arrived = [](const Pose& p) { return p.allFinite(); };
  if (!arrived(d.measured[0])) {
    const auto repeats = data.measured.begin() + static_cast<long>(delay);
    const auto repeat = std::find_if(data.measured.begin(), repeats, arrived);
    const auto later = std::find_if(d.measured.begin(), d.measured.end(), arrived);
    require(repeat != repeats || later != d.measured.end(), "every pose of the set was lost");
    d.measured[0] = repeat != repeats ? *repeat : *later;
  }
  d.measured = estimation::smooth_poses(model, settings, {d.measured, d.torque, d.wheel_speeds});
  return d;
}

}  // namespace anpc::ident
