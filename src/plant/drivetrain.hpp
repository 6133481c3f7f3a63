#pragma once
// The plant's integrator for a non-ideal Drivetrain (include/anpc/plant/robot.hpp), and what it
// shares with the closed-form one in robot.cpp. Private to the plant.

#include <span>

#include "anpc/plant/robot.hpp"

namespace anpc::plant::detail {

/// The parameters in force from t on: the last event at or before t, else the initial ones.
[[nodiscard]] const Parameters& parameters_at(const Robot::Settings& s, double t_s);
/// The time of the first event in (t_a, t_b), or t_b (events sorted by time).
[[nodiscard]] double next_event(std::span<const ParameterEvent> events, double t_a, double t_b);
/// Earliest start of a step disturbance in (t_a, t_b), or t_b: the state is not smooth there.
[[nodiscard]] double next_disturbance_kink(const Disturbance& d, double t_a, double t_b);

/// The plant state with the drivetrain's own: the wheel speeds (R, L) [rad/s] (the plant's v and
/// omega are derived from them) and the motor torques (R, L) [N m].
struct DrivetrainState {
  PlantState plant;
  Eigen::Vector2d wheel_speeds_radps{0, 0};
  Torques motor_torques{0, 0};
};

/// (phi_R_dot, phi_L_dot) of (v, omega) for the wheel radii of `p` and `d`.
[[nodiscard]] Eigen::Vector2d wheel_speeds(const Parameters& p, const Drivetrain& d, double v_mps,
                                           double omega_radps);

/// Advances `state` over [t0, t0 + dt] under the saturated command `tau_command`: `panels` equal
/// panels of s.rk4_steps_per_panel RK4 steps each, cut at the parameter events and the starts of
/// step disturbances, and at each instant a wheel stops or breaks away. Writes the pose at the
/// end of panel i to panel_poses[i] for the first panel_poses.size() panels. Allocation-free.
void integrate_drivetrain(const Robot::Settings& s, DrivetrainState& state, double t0_s,
                          double dt_s, const Torques& tau_command, std::span<Pose> panel_poses);

}  // namespace anpc::plant::detail
