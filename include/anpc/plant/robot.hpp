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

#include <limits>
#include <span>
#include <vector>

#include "anpc/core/types.hpp"
#include "anpc/plant/disturbance.hpp"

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

/// Symmetric saturation of each wheel's torque [N m]; infinite means no limit.
struct TorqueLimits {
  double max_abs_right_Nm = std::numeric_limits<double>::infinity();
  double max_abs_left_Nm = std::numeric_limits<double>::infinity();

  [[nodiscard]] bool active() const {
    return max_abs_right_Nm < std::numeric_limits<double>::infinity() ||
           max_abs_left_Nm < std::numeric_limits<double>::infinity();
  }
  [[nodiscard]] Torques clamp(const Torques& tau) const;
  void validate() const;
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

/// The robot with its disturbance, actuator limits and parameter events.
class Robot {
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
  };

  /// Throws std::invalid_argument on bad settings.
  explicit Robot(Settings settings);

  void reset(const PlantState& state, double t_s = 0.0);

  /// Applies `tau_command` (saturated to the limits) over [t, t + ts] and returns the torques
  /// actually applied. substep_poses[i] receives the pose at the end of internal panel i, for the
  /// first min(substep_poses.size(), panels_per_sample) panels (pass panels_per_sample poses for
  /// all; the last is then the pose at the end of the sample). Event times and step
  /// disturbances inside a sample split a panel, which only makes the integration finer.
  /// Allocation-free.
  Torques step(const Torques& tau_command, double ts_s, std::span<Pose> substep_poses = {});

  [[nodiscard]] const PlantState& state() const { return state_; }
  [[nodiscard]] double time_s() const { return time_s_; }
  /// Parameters in force at the present time.
  [[nodiscard]] const Parameters& parameters() const { return current_; }
  [[nodiscard]] const Settings& settings() const { return settings_; }

 private:
  [[nodiscard]] const Parameters& parameters_at(double t_s) const;

  Settings settings_;
  PlantState state_{};
  double time_s_ = 0.0;
  Parameters current_{};
};

}  // namespace anpc::plant
