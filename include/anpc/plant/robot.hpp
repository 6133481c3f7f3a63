#pragma once
// The simulated differential-drive robot of section II (eqs. 4, 8, 9):
//
//   x_dot = v cos(theta)    v_dot     = (tau_L + tau_R) / (M r)       + d_v(t)
//   y_dot = v sin(theta)    omega_dot = L (tau_L - tau_R) / (2 r I)   + d_omega(t)
//   theta_dot = omega
//
// Paper's sign convention: a larger *left* torque turns the robot counter-clockwise.
// Torques are held over each sample (zero-order hold). Within a sample v, omega and theta are
// integrated in closed form (constant acceleration plus the closed-form disturbance integrals);
// x and y by composite 4-point Gauss-Legendre quadrature of v cos(theta), v sin(theta). Panels
// are cut at parameter events and at the starts of step disturbances, where the integrand is not
// smooth, so those cost no accuracy either.
//
// A Drivetrain (wheel friction, motor lag, unequal wheel radii) makes the plant differ from eqs.
// 8-9: each wheel's torque is then tau_i + f_i with friction f_i, acting at its own radius r_i,
//
//   v_dot     = (tau_R + f_R) / (M r_R) + (tau_L + f_L) / (M r_L)                + d_v(t)
//   omega_dot = L ((tau_L + f_L) / r_L - (tau_R + f_R) / r_R) / (2 I)            + d_omega(t)
//   v = (r_R phi_R_dot + r_L phi_L_dot) / 2,   omega = (r_L phi_L_dot - r_R phi_R_dot) / L,
//
// and under a lag the motor torque follows the saturated command, tau_dot = (tau_c - tau) / T.
// That state is integrated by RK4 on the wheel speeds (src/plant/drivetrain.cpp): a wheel's
// Coulomb friction keeps one sign while it turns, the instant it stops or breaks away is found by
// bisection, and a wheel at rest is held at rest while the friction it needs is within c.
// With the default Drivetrain none of this runs: the closed form above, unchanged.

#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "anpc/core/types.hpp"
#include "anpc/plant/disturbance.hpp"
#include "anpc/plant/limits.hpp"
#include "anpc/plant/plant.hpp"

namespace anpc::plant {

/// Physical parameters; defaults are the paper's (its ref. [18]).
struct Parameters {
  double mass_kg = 0.65;
  double inertia_kgm2 = 0.36;
  double axle_length_m = 0.105;   ///< L, distance between the wheels
  double wheel_radius_m = 0.033;  ///< r

  /// Linear acceleration per N m of torque sum: 1 / (M r) [m/s^2 / N m].
  [[nodiscard]] double linear_gain() const { return 1.0 / (mass_kg * wheel_radius_m); }
  /// Angular acceleration per N m of (tau_L - tau_R): L / (2 r I) [rad/s^2 / N m].
  [[nodiscard]] double angular_gain() const {
    return axle_length_m / (2.0 * wheel_radius_m * inertia_kgm2);
  }
  /// Throws std::invalid_argument naming the parameter when one is not finite and positive.
  void validate() const;
  friend bool operator==(const Parameters&, const Parameters&) = default;
};

/// One wheel's friction, a torque opposing its rotation phi_dot: b phi_dot (viscous) plus
/// c sign(phi_dot) (Coulomb); a wheel at rest stays at rest while the torque needed to hold it
/// is at most c.
struct WheelFriction {
  double viscous_Nms = 0.0;  ///< b [N m s/rad]
  double coulomb_Nm = 0.0;   ///< c [N m]
  friend bool operator==(const WheelFriction&, const WheelFriction&) = default;
};

/// How the simulated robot differs from the model of eqs. 8-9 beyond its Parameters: friction at
/// each wheel, a first-order lag of the motors and each wheel's own radius. No controller knows
/// these. The defaults are none of them, and the plant is then eqs. 8-9 exactly.
struct Drivetrain {
  WheelFriction right, left;
  double actuator_time_constant_s = 0.0;       ///< T of the motors; 0: none
  std::optional<double> wheel_radius_right_m;  ///< unset: Parameters::wheel_radius_m
  std::optional<double> wheel_radius_left_m;   ///< unset: Parameters::wheel_radius_m

  [[nodiscard]] bool ideal() const {
    return right == WheelFriction{} && left == WheelFriction{} && actuator_time_constant_s == 0.0 &&
           !wheel_radius_right_m && !wheel_radius_left_m;
  }
  /// Throws std::invalid_argument naming the setting when one is negative, not finite, or a
  /// radius is not positive.
  void validate() const;
  friend bool operator==(const Drivetrain&, const Drivetrain&) = default;
};

/// From `time_s` on, the plant has `parameters` (e.g. a payload picked up mid-run).
struct ParameterEvent {
  double time_s = 0.0;
  Parameters parameters;
};

/// Time derivative of the plant state (x_dot, y_dot, theta_dot, v_dot, omega_dot), for tests and
/// for integrators other than the closed-form one.
[[nodiscard]] Eigen::Matrix<double, 5, 1> state_derivative(const Parameters& p,
                                                           const Disturbance& d,
                                                           const PlantState& s, double t_s,
                                                           const Torques& tau);

/// Advances the state over [t0, t0 + dt] with constant torques and constant parameters.
/// `panels` (>= 1) Gauss-Legendre panels are used for the position; the pose at the end of
/// panel i is written to panel_poses[i] for the first min(panel_poses.size(), panels) panels.
/// Allocation-free.
[[nodiscard]] PlantState integrate_interval(const Parameters& p, const Disturbance& d,
                                            const PlantState& s0, double t0_s, double dt_s,
                                            const Torques& tau, int panels,
                                            std::span<Pose> panel_poses = {});

/// The catalogue robot with its disturbance, actuator limits, parameter events and drivetrain.
class Robot final : public Plant {
 public:
  struct Settings {
    Parameters parameters;
    Disturbance disturbance;
    TorqueLimits limits;
    std::vector<ParameterEvent> events;  ///< any order; sorted at construction
    /// Internal integration panels per sample. 2 is the smallest count for which doubling it
    /// moves the pose by less than 1e-9 m over 200 samples of 0.5 s at up to 1 m/s and 3 rad/s
    /// (measured: 1.6e-10 m; 1 panel gives 4e-8 m). The error scales as (ts / panels)^8: raise
    /// it for longer samples or faster motion, or for finer substep poses.
    int panels_per_sample = 2;
    /// Friction, motor lag and each wheel's radius (none by default).
    Drivetrain drivetrain;
    /// RK4 steps per panel when the drivetrain is not ideal. The error scales as
    /// (ts / (panels * steps))^4: over 200 samples of 0.5 s at up to 0.6 m/s and 3 rad/s, with
    /// b = 5e-4 N m s/rad, c = 1e-3 N m, T = 0.05 s and a 2 % larger right wheel, the pose moves
    /// by 2e-5 m at 16 steps against 2048, 1e-6 at 32, 1e-7 at 64, 6e-9 at 128 and 3e-10
    /// (round-off) at 256 (tests/plant/drivetrain_test.cpp checks 128 against 256). The lag is
    /// what needs them: without it 32 steps reach 2e-9 m. About 140 us a sample at 128.
    int rk4_steps_per_panel = 128;
  };

  /// Throws std::invalid_argument on bad settings.
  explicit Robot(Settings settings);

  void reset(const PlantState& state, double t_s = 0.0) override;

  /// Applies `tau_command` (saturated to the limits) over [t, t + ts] and returns the saturated
  /// command, the torques actually applied (under a motor lag, what the motors were told; their
  /// torque follows it, motor_torques()). substep_poses[i] receives the pose at the end of internal
  /// panel i, for the first min(substep_poses.size(), panels_per_sample) panels (pass
  /// panels_per_sample poses for all; the last is then the pose at the end of the sample). Event
  /// times and step disturbances inside a sample split a panel, which only makes the integration
  /// finer. Allocation-free.
  /// (Plant::step asks for poses at equal fractions of the sample: pass panels_per_sample
  /// poses, or a count that divides it, for those.)
  Torques step(const Torques& tau_command, double ts_s,
               std::span<Pose> substep_poses = {}) override;

  [[nodiscard]] const PlantState& state() const override { return state_; }
  /// Under a drivetrain, its wheel speeds; else those of (v, omega) rolling without slip.
  [[nodiscard]] Eigen::Vector2d wheel_speeds_radps() const override;
  [[nodiscard]] double time_s() const override { return time_s_; }
  [[nodiscard]] TorqueLimits torque_limits() const override { return settings_.limits; }
  [[nodiscard]] int substeps_per_sample() const override { return settings_.panels_per_sample; }
  /// Parameters in force at the present time.
  [[nodiscard]] const Parameters& parameters() const { return current_; }
  [[nodiscard]] const Settings& settings() const { return settings_; }
  /// The motors' torque now (R, L) [N m]: under a lag, the state that follows the command (zero
  /// after reset); without one, the last saturated command. Plant truth, for tests.
  [[nodiscard]] const Torques& motor_torques() const { return motor_torques_; }

 private:
  [[nodiscard]] const Parameters& parameters_at(double t_s) const;

  Settings settings_;
  PlantState state_{};
  double time_s_ = 0.0;
  Parameters current_{};
  // The drivetrain's own state (used only when it is not ideal): the wheel speeds (R, L) [rad/s],
  // kept so that a wheel at rest stays exactly at rest from one sample to the next, and the
  // motor torques.
  Eigen::Vector2d wheel_speeds_radps_{0, 0};
  Torques motor_torques_{0, 0};
};

}  // namespace anpc::plant
