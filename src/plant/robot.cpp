#include "anpc/plant/robot.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "drivetrain.hpp"

namespace anpc::plant {

namespace detail {

double next_disturbance_kink(const Disturbance& d, double t_a, double t_b) {
  double out = t_b;
  for (const auto* channel : {&d.linear, &d.angular}) {
    for (const auto& term : *channel) {
      if (!term.smooth() && term.start_s > t_a && term.start_s < out) out = term.start_s;
    }
  }
  return out;
}

double next_event(std::span<const ParameterEvent> events, double t_a, double t_b) {
  for (const auto& e : events) {  // sorted by time
    if (e.time_s > t_a) return std::min(e.time_s, t_b);
  }
  return t_b;
}

const Parameters& parameters_at(const Robot::Settings& s, double t_s) {
  const Parameters* p = &s.parameters;
  for (const auto& e : s.events) {
    if (e.time_s <= t_s) p = &e.parameters;
  }
  return *p;
}

}  // namespace detail

namespace {

void require_positive(double value, const char* name) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string(name) + " must be a finite positive number, got " +
                                std::to_string(value));
  }
}

// 4-point Gauss-Legendre nodes and weights on [0, 1].
constexpr double kGaussNode[4] = {0.5 - 0.5 * 0.8611363115940526, 0.5 - 0.5 * 0.3399810435848563,
                                  0.5 + 0.5 * 0.3399810435848563, 0.5 + 0.5 * 0.8611363115940526};
constexpr double kGaussWeight[4] = {0.5 * 0.3478548451374538, 0.5 * 0.6521451548625461,
                                    0.5 * 0.6521451548625461, 0.5 * 0.3478548451374538};

// The disturbance integrals the closed form needs at time t: D1 on both channels (for v and
// omega) and D2 on the angular channel (for theta).
struct DisturbanceIntegrals {
  double d1_v = 0.0, d1_w = 0.0, d2_w = 0.0;
};

DisturbanceIntegrals disturbance_integrals(const Disturbance& d, double t) {
  DisturbanceIntegrals out;
  for (const auto& term : d.linear) out.d1_v += term.integral(t);
  for (const auto& term : d.angular) {
    const Eigen::Vector2d both = term.integrals(t);
    out.d1_w += both.x();
    out.d2_w += both.y();
  }
  return out;
}

// Advances `s` from t_a to t_b over which the torques, the parameters and the disturbance are
// smooth: v, omega and theta in closed form (constant accelerations plus the disturbance
// integrals), x and y by 4-point Gauss-Legendre of v cos(theta), v sin(theta).
// `at_a` holds the disturbance integrals at t_a on entry and at t_b on exit.
void advance_piece(const Parameters& p, const Disturbance& d, PlantState& s, double t_a, double t_b,
                   const Torques& tau, DisturbanceIntegrals& at_a) {
  const double a_v = p.linear_gain() * (tau.y() + tau.x());
  const double a_w = p.angular_gain() * (tau.y() - tau.x());
  const double h = t_b - t_a;
  const bool disturbed = !d.empty();
  // v, omega, theta at t_a + u (eqs. 8-9 integrated once and twice).
  const auto kinematics = [&](double u, double& v, double& w, double& theta,
                              DisturbanceIntegrals& at_u) {
    v = s.v_mps + a_v * u;
    w = s.omega_radps + a_w * u;
    theta = s.theta_rad + (s.omega_radps + 0.5 * a_w * u) * u;
    if (disturbed) {
      at_u = disturbance_integrals(d, t_a + u);
      v += at_u.d1_v - at_a.d1_v;
      w += at_u.d1_w - at_a.d1_w;
      theta += at_u.d2_w - at_a.d2_w - u * at_a.d1_w;
    }
  };
  double x = s.x_m, y = s.y_m, v = 0.0, w = 0.0, theta = 0.0, distance = 0.0;
  DisturbanceIntegrals at_u;
  for (int node = 0; node < 4; ++node) {
    kinematics(kGaussNode[node] * h, v, w, theta, at_u);
    const double weight = h * kGaussWeight[node] * v;
    distance += weight;
    x += weight * std::cos(theta);
    y += weight * std::sin(theta);
  }
  const double theta_start = s.theta_rad;
  kinematics(h, v, w, theta, at_u);
  // The wheels turn by (distance -/+ heading change L / 2) / r over the piece.
  const double turn = 0.5 * p.axle_length_m * (theta - theta_start);
  s.wheel_angle_right_rad += (distance - turn) / p.wheel_radius_m;
  s.wheel_angle_left_rad += (distance + turn) / p.wheel_radius_m;
  s.x_m = x;
  s.y_m = y;
  s.theta_rad = theta;
  s.v_mps = v;
  s.omega_radps = w;
  if (disturbed) at_a = at_u;
}

// Integrates over [t0, t0 + dt] in `panels` equal panels, each cut further at the parameter
// events and at the starts of step disturbances inside it. `parameters_at(t)` gives the
// parameters in force from t on. Writes the pose at the end of panel i to panel_poses[i] for the
// first panel_poses.size() panels.
template <typename ParametersAt>
PlantState integrate_panels(ParametersAt&& parameters_at, std::span<const ParameterEvent> events,
                            const Disturbance& d, PlantState s, double t0, double dt,
                            const Torques& tau, int panels, std::span<Pose> panel_poses) {
  DisturbanceIntegrals at_t = d.empty() ? DisturbanceIntegrals{} : disturbance_integrals(d, t0);
  const double h = dt / panels;
  double t = t0;
  for (int panel = 0; panel < panels; ++panel) {
    const double panel_end = panel + 1 == panels ? t0 + dt : t0 + (panel + 1) * h;
    while (t < panel_end) {
      const double piece_end =
          detail::next_disturbance_kink(d, t, detail::next_event(events, t, panel_end));
      advance_piece(parameters_at(t), d, s, t, piece_end, tau, at_t);
      t = piece_end;
    }
    if (static_cast<std::size_t>(panel) < panel_poses.size()) panel_poses[panel] = s.pose();
  }
  return s;
}

}  // namespace

void Parameters::validate() const {
  require_positive(mass_kg, "mass_kg");
  require_positive(inertia_kgm2, "inertia_kgm2");
  require_positive(axle_length_m, "axle_length_m");
  require_positive(wheel_radius_m, "wheel_radius_m");
}

Torques TorqueLimits::clamp(const Torques& tau) const {
  return {std::clamp(tau.x(), -max_abs_right_Nm, max_abs_right_Nm),
          std::clamp(tau.y(), -max_abs_left_Nm, max_abs_left_Nm)};
}

void TorqueLimits::validate() const {
  require_positive(
      max_abs_right_Nm == std::numeric_limits<double>::infinity() ? 1.0 : max_abs_right_Nm,
      "max_abs_right_Nm");
  require_positive(
      max_abs_left_Nm == std::numeric_limits<double>::infinity() ? 1.0 : max_abs_left_Nm,
      "max_abs_left_Nm");
}

Eigen::Matrix<double, 5, 1> state_derivative(const Parameters& p, const Disturbance& d,
                                             const PlantState& s, double t_s, const Torques& tau) {
  const Eigen::Vector2d dist = d.value(t_s);
  Eigen::Matrix<double, 5, 1> out;
  out << s.v_mps * std::cos(s.theta_rad), s.v_mps * std::sin(s.theta_rad), s.omega_radps,
      p.linear_gain() * (tau.y() + tau.x()) + dist.x(),
      p.angular_gain() * (tau.y() - tau.x()) + dist.y();
  return out;
}

PlantState integrate_interval(const Parameters& p, const Disturbance& d, const PlantState& s0,
                              double t0_s, double dt_s, const Torques& tau, int panels,
                              std::span<Pose> panel_poses) {
  return integrate_panels([&p](double) -> const Parameters& { return p; }, {}, d, s0, t0_s, dt_s,
                          tau, std::max(panels, 1), panel_poses);
}

Robot::Robot(Settings settings) : settings_(std::move(settings)) {
  settings_.parameters.validate();
  settings_.limits.validate();
  settings_.drivetrain.validate();
  for (const auto& [count, name] :
       {std::pair{settings_.panels_per_sample, "panels_per_sample"},
        std::pair{settings_.rk4_steps_per_panel, "rk4_steps_per_panel"}}) {
    if (count < 1 || count > 10000) {
      throw std::invalid_argument(std::string(name) + " must be in [1, 10000], got " +
                                  std::to_string(count));
    }
  }
  for (const auto& e : settings_.events) {
    if (!std::isfinite(e.time_s)) throw std::invalid_argument("event time must be finite");
    e.parameters.validate();
  }
  // Stable insertion sort (events at one time keep their order, the last one wins). Not
  // std::stable_sort: its buffer comes from the nothrow operator new, which the tests'
  // allocation counter does not replace, so a sanitizer build reports a new/free mismatch.
  const auto earlier = [](const ParameterEvent& a, const ParameterEvent& b) {
    return a.time_s < b.time_s;
  };
  auto& events = settings_.events;
  for (auto it = events.begin(); it != events.end(); ++it) {
    std::rotate(std::upper_bound(events.begin(), it, *it, earlier), it, it + 1);
  }
  reset(PlantState{}, 0.0);
}

void Robot::reset(const PlantState& state, double t_s) {
  state_ = state;
  time_s_ = t_s;
  current_ = parameters_at(t_s);
  motor_torques_ = Torques::Zero();
  wheel_speeds_radps_ =
      detail::wheel_speeds(current_, settings_.drivetrain, state.v_mps, state.omega_radps);
}

Eigen::Vector2d Robot::wheel_speeds_radps() const {
  if (!settings_.drivetrain.ideal()) return wheel_speeds_radps_;
  return detail::wheel_speeds(current_, settings_.drivetrain, state_.v_mps, state_.omega_radps);
}

std::string_view to_string(PlantFault fault) {
  switch (fault) {
    case PlantFault::None:
      return "none";
    case PlantFault::NonFinite:
      return "non_finite";
    case PlantFault::Flipped:
      return "flipped";
    case PlantFault::LeftFloor:
      return "left_floor";
  }
  return "unknown";
}

const Parameters& Robot::parameters_at(double t_s) const {
  return detail::parameters_at(settings_, t_s);
}

Torques Robot::step(const Torques& tau_command, double ts_s, std::span<Pose> substep_poses) {
  const Torques tau = settings_.limits.clamp(tau_command);
  if (!settings_.drivetrain.ideal()) {
    detail::DrivetrainState s{state_, wheel_speeds_radps_, motor_torques_};
    detail::integrate_drivetrain(settings_, s, time_s_, ts_s, tau, substep_poses);
    state_ = s.plant;
    wheel_speeds_radps_ = s.wheel_speeds_radps;
    motor_torques_ = s.motor_torques;
    time_s_ += ts_s;
    current_ = parameters_at(time_s_);
    return tau;
  }
  motor_torques_ = tau;
  state_ = integrate_panels([this](double t) -> const Parameters& { return parameters_at(t); },
                            settings_.events, settings_.disturbance, state_, time_s_, ts_s, tau,
                            settings_.panels_per_sample, substep_poses);
  time_s_ += ts_s;
  current_ = parameters_at(time_s_);
  return tau;
}

}  // namespace anpc::plant
