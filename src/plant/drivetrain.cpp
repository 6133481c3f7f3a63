#include "drivetrain.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

namespace anpc::plant {

namespace {

void require_non_negative(double value, const char* name) {
  if (!std::isfinite(value) || value < 0.0) {
    throw std::invalid_argument(std::string(name) + " must be a finite number >= 0, got " +
                                std::to_string(value));
  }
}

}  // namespace

void Drivetrain::validate() const {
  require_non_negative(right.viscous_Nms, "viscous friction of the right wheel (N m s/rad)");
  require_non_negative(left.viscous_Nms, "viscous friction of the left wheel (N m s/rad)");
  require_non_negative(right.coulomb_Nm, "Coulomb friction of the right wheel (N m)");
  require_non_negative(left.coulomb_Nm, "Coulomb friction of the left wheel (N m)");
  require_non_negative(actuator_time_constant_s, "actuator_time_constant_s");
  for (const auto& [radius, name] : {std::pair{wheel_radius_right_m, "wheel_radius_right_m"},
                                     std::pair{wheel_radius_left_m, "wheel_radius_left_m"}}) {
    if (radius && (!std::isfinite(*radius) || *radius <= 0.0)) {
      throw std::invalid_argument(std::string(name) + " must be a finite positive number, got " +
                                  std::to_string(*radius));
    }
  }
}

namespace detail {

namespace {

// The state RK4 advances: x, y, theta, phi_R, phi_L, phi_R_dot, phi_L_dot, tau_R, tau_L.
using State = Eigen::Matrix<double, 9, 1>;
constexpr int kWheelSpeed = 5;
constexpr int kMotorTorque = 7;

// What each wheel does over a step: 0 it is held at rest by its friction, +1 or -1 it turns
// forwards or backwards (its Coulomb friction keeps that sign until the wheel stops).
using Mode = std::array<int, 2>;

// The linear maps of the model for one set of parameters and wheel radii.
struct Geometry {
  double r_right = 0.0, r_left = 0.0;
  Eigen::Matrix2d to_wheels;    // (v, omega) -> (phi_R_dot, phi_L_dot)
  Eigen::Matrix2d from_wheels;  // (phi_R_dot, phi_L_dot) -> (v, omega)
  Eigen::Matrix2d gain;         // wheel torques (R, L) -> (v_dot, omega_dot)
  Eigen::Matrix2d wheel_gain;   // wheel torques -> wheel accelerations: to_wheels * gain
  Eigen::Matrix2d wheel_gain_inverse;
};

Geometry geometry(const Parameters& p, const Drivetrain& d) {
  Geometry g;
  g.r_right = d.wheel_radius_right_m.value_or(p.wheel_radius_m);
  g.r_left = d.wheel_radius_left_m.value_or(p.wheel_radius_m);
  const double half_axle = 0.5 * p.axle_length_m;
  g.to_wheels << 1.0 / g.r_right, -half_axle / g.r_right, 1.0 / g.r_left, half_axle / g.r_left;
  g.from_wheels << 0.5 * g.r_right, 0.5 * g.r_left, -g.r_right / p.axle_length_m,
      g.r_left / p.axle_length_m;
  // Eqs. 8-9 with each wheel's force tau_i / r_i.
  g.gain << 1.0 / (p.mass_kg * g.r_right), 1.0 / (p.mass_kg * g.r_left),
      -half_axle / (p.inertia_kgm2 * g.r_right), half_axle / (p.inertia_kgm2 * g.r_left);
  g.wheel_gain = g.to_wheels * g.gain;
  g.wheel_gain_inverse = g.wheel_gain.inverse();
  return g;
}

struct Model {
  const Geometry& g;
  const Drivetrain& drivetrain;
  const Disturbance& disturbance;
  const Torques& command;
};

struct Forces {
  Eigen::Vector2d friction{0, 0};      // f (R, L) [N m]
  Eigen::Vector2d acceleration{0, 0};  // (phi_R_dot_dot, phi_L_dot_dot) [rad/s^2]
};

const WheelFriction& friction_of(const Drivetrain& d, int wheel) {
  return wheel == 0 ? d.right : d.left;
}

// The friction and the wheel accelerations in `mode`: a turning wheel's friction is
// -b phi_dot - c sign; a wheel held at rest gets the friction that keeps its acceleration zero.
Forces forces(const Model& m, const Mode& mode, const Eigen::Vector2d& w,
              const Eigen::Vector2d& tau, double t) {
  const Geometry& g = m.g;
  const Eigen::Vector2d e = m.disturbance.empty()
                                ? Eigen::Vector2d::Zero()
                                : Eigen::Vector2d(g.to_wheels * m.disturbance.value(t));
  Forces out;
  for (int i = 0; i < 2; ++i) {
    if (mode[i] == 0) continue;
    const WheelFriction& f = friction_of(m.drivetrain, i);
    out.friction[i] = -f.viscous_Nms * w[i] - f.coulomb_Nm * mode[i];
  }
  if (mode[0] == 0 && mode[1] == 0) {
    out.friction = -g.wheel_gain_inverse * e - tau;
  } else if (mode[0] == 0 || mode[1] == 0) {
    const int i = mode[0] == 0 ? 0 : 1, j = 1 - i;
    const Eigen::Matrix2d& W = g.wheel_gain;
    out.friction[i] = -(W(i, j) * (tau[j] + out.friction[j]) + e[i]) / W(i, i) - tau[i];
  }
  out.acceleration = g.wheel_gain * (tau + out.friction) + e;
  for (int i = 0; i < 2; ++i) {
    if (mode[i] == 0) out.acceleration[i] = 0.0;
  }
  return out;
}

State derivative(const Model& m, const Mode& mode, const State& z, double t) {
  const Eigen::Vector2d w = z.segment<2>(kWheelSpeed);
  const Eigen::Vector2d tau = z.segment<2>(kMotorTorque);
  const Forces f = forces(m, mode, w, tau, t);
  const Eigen::Vector2d velocity = m.g.from_wheels * w;  // (v, omega)
  const double lag = m.drivetrain.actuator_time_constant_s;
  const Eigen::Vector2d tau_dot =
      lag > 0.0 ? Eigen::Vector2d((m.command - tau) / lag) : Eigen::Vector2d::Zero();
  State out;
  out << velocity.x() * std::cos(z[2]), velocity.x() * std::sin(z[2]), velocity.y(), w,
      f.acceleration, tau_dot;
  return out;
}

State rk4(const Model& m, const Mode& mode, const State& z, double t, double h) {
  const State k1 = derivative(m, mode, z, t);
  const State k2 = derivative(m, mode, z + 0.5 * h * k1, t + 0.5 * h);
  const State k3 = derivative(m, mode, z + 0.5 * h * k2, t + 0.5 * h);
  const State k4 = derivative(m, mode, z + h * k3, t + h);
  return z + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

// A held wheel's friction may reach its Coulomb level and no further (the tolerance is round-off
// of the 2 x 2 solve).
bool within_coulomb(double friction_Nm, double coulomb_Nm) {
  return std::abs(friction_Nm) <= coulomb_Nm * (1.0 + 1e-12) + 1e-300;
}

// True when `mode` holds at z: a held wheel needs at most its Coulomb friction, a wheel leaving
// rest accelerates the way it turns.
bool consistent(const Model& m, const Mode& mode, const State& z, double t) {
  const Forces f = forces(m, mode, z.segment<2>(kWheelSpeed), z.segment<2>(kMotorTorque), t);
  for (int i = 0; i < 2; ++i) {
    if (mode[i] == 0) {
      if (!within_coulomb(f.friction[i], friction_of(m.drivetrain, i).coulomb_Nm)) return false;
    } else if (z[kWheelSpeed + i] == 0.0 && mode[i] * f.acceleration[i] <= 0.0) {
      return false;
    }
  }
  return true;
}

// The mode at z: a turning wheel keeps its direction; for a wheel at rest, held, forwards or
// backwards, whichever is consistent (the wheel-acceleration map is symmetric positive
// definite, so one is).
Mode choose_mode(const Model& m, const State& z, double t) {
  std::array<std::array<int, 3>, 2> options{};
  std::array<int, 2> count{};
  for (int i = 0; i < 2; ++i) {
    const double w = z[kWheelSpeed + i];
    if (w != 0.0) {
      options[i] = {w > 0.0 ? 1 : -1, 0, 0};
      count[i] = 1;
    } else {
      options[i] = {0, 1, -1};
      count[i] = 3;
    }
  }
  for (int a = 0; a < count[0]; ++a) {
    for (int b = 0; b < count[1]; ++b) {
      const Mode mode{options[0][a], options[1][b]};
      if (consistent(m, mode, z, t)) return mode;
    }
  }
  // Round-off left no mode consistent: a wheel at rest turns the way its torque pushes it.
  const Forces free = forces(m, {1, 1}, Eigen::Vector2d::Zero(), z.segment<2>(kMotorTorque), t);
  Mode mode{};
  for (int i = 0; i < 2; ++i) {
    const double w = z[kWheelSpeed + i];
    const double push = w != 0.0 ? w : free.acceleration[i];
    mode[i] = push > 0.0 ? 1 : (push < 0.0 ? -1 : 0);
  }
  return mode;
}

// True when `mode` has stopped holding at z: a turning wheel has stopped or reversed, or a held
// wheel needs more than its Coulomb friction.
bool mode_ends(const Model& m, const Mode& mode, const State& z, double t) {
  for (int i = 0; i < 2; ++i) {
    if (mode[i] != 0 && mode[i] * z[kWheelSpeed + i] <= 0.0) return true;
  }
  if (mode[0] != 0 && mode[1] != 0) return false;
  const Forces f = forces(m, mode, z.segment<2>(kWheelSpeed), z.segment<2>(kMotorTorque), t);
  for (int i = 0; i < 2; ++i) {
    if (mode[i] == 0 && !within_coulomb(f.friction[i], friction_of(m.drivetrain, i).coulomb_Nm)) {
      return true;
    }
  }
  return false;
}

// Mode changes per piece after which the rest of it is stepped without looking for more (a
// guard against round-off ping-pong; a real sample has a handful).
constexpr int kMaxModeChanges = 64;
// Bisection of a mode change down to this fraction of the step.
constexpr int kBisections = 48;

// Advances z from t_a to t_b, over which parameters, command and disturbance are smooth, in
// equal RK4 steps of at most h_max, each ended early at a mode change located by bisection.
void advance_piece(const Model& m, State& z, double t_a, double t_b, double h_max) {
  double t = t_a;
  int changes = 0;
  while (t < t_b) {
    const double left = t_b - t;
    const double steps = std::max(1.0, std::ceil(left / h_max - 1e-9));
    double h = left / steps;
    const Mode mode = choose_mode(m, z, t);
    State next = rk4(m, mode, z, t, h);
    bool full = steps == 1.0;
    if (changes < kMaxModeChanges && mode_ends(m, mode, next, t + h)) {
      ++changes;
      double lo = 0.0, hi = h;
      for (int k = 0; k < kBisections; ++k) {
        const double mid = 0.5 * (lo + hi);
        (mode_ends(m, mode, rk4(m, mode, z, t, mid), t + mid) ? hi : lo) = mid;
      }
      h = hi;
      full = full && hi == left;
      next = rk4(m, mode, z, t, h);
      // A wheel that has stopped is at rest exactly; choose_mode then holds it or reverses it.
      for (int i = 0; i < 2; ++i) {
        if (mode[i] != 0 && mode[i] * next[kWheelSpeed + i] <= 0.0) next[kWheelSpeed + i] = 0.0;
      }
    }
    z = next;
    t = full ? t_b : t + h;
  }
}

}  // namespace

Eigen::Vector2d wheel_speeds(const Parameters& p, const Drivetrain& d, double v_mps,
                             double omega_radps) {
  return geometry(p, d).to_wheels * Eigen::Vector2d(v_mps, omega_radps);
}

void integrate_drivetrain(const Robot::Settings& s, DrivetrainState& state, double t0_s,
                          double dt_s, const Torques& tau_command, std::span<Pose> panel_poses) {
  const Drivetrain& d = s.drivetrain;
  PlantState& q = state.plant;
  State z;
  z << q.x_m, q.y_m, q.theta_rad, q.wheel_angle_right_rad, q.wheel_angle_left_rad,
      state.wheel_speeds_radps,
      d.actuator_time_constant_s > 0.0 ? state.motor_torques : tau_command;
  const Parameters* p = &parameters_at(s, t0_s);
  Geometry g = geometry(*p, d);
  const int panels = s.panels_per_sample;
  const double panel_s = dt_s / panels;
  const double h_max = panel_s / s.rk4_steps_per_panel;
  double t = t0_s;
  for (int panel = 0; panel < panels; ++panel) {
    const double panel_end = panel + 1 == panels ? t0_s + dt_s : t0_s + (panel + 1) * panel_s;
    while (t < panel_end) {
      const double piece_end =
          next_disturbance_kink(s.disturbance, t, next_event(s.events, t, panel_end));
      if (const Parameters& now = parameters_at(s, t); &now != p) {
        // The parameters change here; v and omega do not, the wheel speeds follow new radii.
        const Geometry changed = geometry(now, d);
        if (changed.r_right != g.r_right || changed.r_left != g.r_left) {
          z.segment<2>(kWheelSpeed) =
              changed.to_wheels * (g.from_wheels * z.segment<2>(kWheelSpeed)).eval();
        }
        g = changed;
        p = &now;
      }
      advance_piece({g, d, s.disturbance, tau_command}, z, t, piece_end, h_max);
      t = piece_end;
    }
    if (static_cast<std::size_t>(panel) < panel_poses.size()) {
      panel_poses[panel] = Pose(z[0], z[1], z[2]);
    }
  }
  const Eigen::Vector2d velocity = g.from_wheels * z.segment<2>(kWheelSpeed);
  q.x_m = z[0];
  q.y_m = z[1];
  q.theta_rad = z[2];
  q.wheel_angle_right_rad = z[3];
  q.wheel_angle_left_rad = z[4];
  q.v_mps = velocity.x();
  q.omega_radps = velocity.y();
  state.wheel_speeds_radps = z.segment<2>(kWheelSpeed);
  state.motor_torques = z.segment<2>(kMotorTorque);
}

}  // namespace detail

}  // namespace anpc::plant
