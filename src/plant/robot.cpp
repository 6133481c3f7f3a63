#include "anpc/plant/robot.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace anpc::plant {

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

// Closed-form v, omega and theta at t0 + tau for constant accelerations (a_v, a_w) and the
// disturbance, given its integrals at t0.
struct Kinematics {
  double v0, w0, theta0, a_v, a_w, t0;
  Eigen::Vector2d d1_t0, d2_t0;  // disturbance integrals at t0
  const Disturbance* d;

  void at(double tau, double& v, double& w, double& theta) const {
    if (d->empty()) {
      v = v0 + a_v * tau;
      w = w0 + a_w * tau;
      theta = theta0 + w0 * tau + 0.5 * a_w * tau * tau;
      return;
    }
    const Eigen::Vector2d d1 = d->integral(t0 + tau) - d1_t0;
    const double d2_w = d->double_integral(t0 + tau).y() - d2_t0.y() - tau * d1_t0.y();
    v = v0 + a_v * tau + d1.x();
    w = w0 + a_w * tau + d1.y();
    theta = theta0 + w0 * tau + 0.5 * a_w * tau * tau + d2_w;
  }
};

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
  require_positive(max_abs_right_Nm == std::numeric_limits<double>::infinity() ? 1.0
                                                                               : max_abs_right_Nm,
                   "max_abs_right_Nm");
  require_positive(max_abs_left_Nm == std::numeric_limits<double>::infinity() ? 1.0
                                                                             : max_abs_left_Nm,
                   "max_abs_left_Nm");
}

Eigen::Matrix<double, 5, 1> state_derivative(const Parameters& p, const Disturbance& d,
                                             const PlantState& s, double t_s,
                                             const Torques& tau) {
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
  Kinematics k{s0.v_mps,
               s0.omega_radps,
               s0.theta_rad,
               p.linear_gain() * (tau.y() + tau.x()),
               p.angular_gain() * (tau.y() - tau.x()),
               t0_s,
               d.integral(t0_s),
               d.double_integral(t0_s),
               &d};
  const double h = dt_s / panels;
  double x = s0.x_m;
  double y = s0.y_m;
  double v = 0, w = 0, theta = 0;
  for (int panel = 0; panel < panels; ++panel) {
    const double start = panel * h;
    for (int node = 0; node < 4; ++node) {
      k.at(start + kGaussNode[node] * h, v, w, theta);
      x += h * kGaussWeight[node] * v * std::cos(theta);
      y += h * kGaussWeight[node] * v * std::sin(theta);
    }
    if (!panel_poses.empty()) {
      k.at(start + h, v, w, theta);
      panel_poses[panel] = Pose(x, y, theta);
    }
  }
  k.at(dt_s, v, w, theta);
  return {x, y, theta, v, w};
}

Robot::Robot(Settings settings) : settings_(std::move(settings)) {
  settings_.parameters.validate();
  settings_.limits.validate();
  if (settings_.panels_per_sample < 1 || settings_.panels_per_sample > 10000) {
    throw std::invalid_argument("panels_per_sample must be in [1, 10000], got " +
                                std::to_string(settings_.panels_per_sample));
  }
  for (const auto& e : settings_.events) {
    if (!std::isfinite(e.time_s)) throw std::invalid_argument("event time must be finite");
    e.parameters.validate();
  }
  std::stable_sort(settings_.events.begin(), settings_.events.end(),
                   [](const ParameterEvent& a, const ParameterEvent& b) {
                     return a.time_s < b.time_s;
                   });
  reset(PlantState{}, 0.0);
}

void Robot::reset(const PlantState& state, double t_s) {
  state_ = state;
  time_s_ = t_s;
  current_ = parameters_at(t_s);
}

const Parameters& Robot::parameters_at(double t_s) const {
  const Parameters* p = &settings_.parameters;
  for (const auto& e : settings_.events) {
    if (e.time_s <= t_s) p = &e.parameters;
  }
  return *p;
}

Torques Robot::step(const Torques& tau_command, double ts_s, std::span<Pose> substep_poses) {
  const Torques tau = settings_.limits.clamp(tau_command);
  const int panels = settings_.panels_per_sample;
  const double t_end = time_s_ + ts_s;
  const bool want_poses = substep_poses.size() == static_cast<std::size_t>(panels);
  // Integrate panel by panel so that an event inside the sample takes effect at its own time.
  const double h = ts_s / panels;
  for (int panel = 0; panel < panels; ++panel) {
    const double panel_end = panel + 1 == panels ? t_end : time_s_ + h;
    double t = time_s_;
    while (t < panel_end) {
      double segment_end = panel_end;
      for (const auto& e : settings_.events) {
        if (e.time_s > t && e.time_s < segment_end) segment_end = e.time_s;
      }
      current_ = parameters_at(t);
      state_ = integrate_interval(current_, settings_.disturbance, state_, t, segment_end - t, tau,
                                  1);
      t = segment_end;
    }
    time_s_ = panel_end;
    if (want_poses) substep_poses[panel] = state_.pose();
  }
  time_s_ = t_end;
  current_ = parameters_at(time_s_);
  return tau;
}

}  // namespace anpc::plant
