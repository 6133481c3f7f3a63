#pragma once
// Identification data (docs/paper-notes.md sec. 4): PRBS on the wheel torques, 0.5 s sample time,
// superposed on a weak stabilising feedback that drives the robot to random waypoints inside the
// working region, so that the data cover the trajectories' region and speeds while the PRBS
// dominates the torques (a strong feedback correlates the torques with the state and biases the
// learned gains: closed-loop identification bias). The feedback sees the robot through the sensor
// and a state estimator on the catalogue robot, like every controller.
//
// The PRBS is drawn on the sum torque (tau_L + tau_R, which accelerates) and on the difference
// torque (tau_L - tau_R, which turns; paper's sign: positive turns counter-clockwise) because the
// two have very different authority (46.6 m/s^2 versus 4.42 rad/s^2 per N m).

#include <cstdint>
#include <vector>

#include "anpc/core/types.hpp"
#include "anpc/estimation/state_estimator.hpp"
#include "anpc/plant/plants.hpp"
#include "anpc/plant/robot.hpp"
#include "anpc/plant/sensor.hpp"
#include "anpc/training/training.hpp"

namespace anpc::ident {

struct ExcitationSettings {
  double sum_amplitude_Nm = 0.004;       ///< PRBS on tau_L + tau_R: +/- this [N m]
  double difference_amplitude_Nm = 0.1;  ///< PRBS on tau_L - tau_R: +/- this [N m]
  double switch_probability = 0.5;       ///< per PRBS sample and channel
  int min_hold_samples = 1;              ///< PRBS samples a value is held at least
  // Working region and speeds of the waypoint feedback.
  double x_min_m = -0.3, x_max_m = 1.8;
  double y_min_m = -1.2, y_max_m = 1.2;
  double speed_min_mps = 0.05, speed_max_mps = 0.3;
  double waypoint_reached_m = 0.2;  ///< a new waypoint is drawn within this distance
  // Weak feedback: the PRBS must dominate the torques.
  double speed_gain_per_s = 0.8;      ///< commanded v_dot = gain (v_desired - v) [1/s]
  double heading_gain_per_s = 0.6;    ///< omega_desired = gain * heading error [1/s]
  double max_turn_rate_radps = 0.4;   ///< |omega_desired| limit [rad/s]
  double turn_rate_gain_per_s = 0.6;  ///< commanded omega_dot = gain (omega_desired - omega)
  void validate() const;              ///< throws std::invalid_argument

  /// These settings for a robot whose model is `nominal` and whose wheels take at most `limits`:
  /// the PRBS amplitudes keep the accelerations they give the catalogue robot (46.6 m/s^2 and
  /// 4.42 rad/s^2 per N m), and shrink so that a wheel's excitation torque stays within 60 % of
  /// its limit (the waypoint feedback takes the rest). The catalogue robot without limits gets
  /// the settings as they are.
  [[nodiscard]] ExcitationSettings for_robot(const plant::Parameters& nominal,
                                             const plant::TorqueLimits& limits) const;
};

struct DataSettings {
  int samples = 2000;          ///< torque samples; the set has samples + 1 poses
  double sample_time_s = 0.5;  ///< Ts; the PRBS switches on the same grid
  std::uint64_t seed = 1;      ///< PRBS, waypoints and sensor noise
  Pose initial_pose{0.75, 0.0, 0.0};
  plant::Robot::Settings robot;  ///< disturbance-free by default (the paper adds it only later)
  plant::EngineSettings engine;  ///< the catalogue robot of `robot`, or a robot file in MuJoCo
  plant::SensorSettings sensor;  ///< noise-free by default; its seed is derived from `seed`
  ExcitationSettings excitation;
  /// What the waypoint feedback and its state estimator believe the robot is: the catalogue's,
  /// never the plant's (`robot`), which only the data record.
  plant::Parameters nominal;
  void validate() const;  ///< throws std::invalid_argument
};

/// One identification run. Index k: pose(k) at t(k); torque(k) is held over [t(k), t(k+1)].
struct IdentificationData {
  double sample_time_s = 0.5;
  std::vector<double> time_s;     ///< samples + 1
  std::vector<PlantState> state;  ///< true plant states, samples + 1; empty for a robot's log
  std::vector<Pose> measured;     ///< measured poses (theta continuous), samples + 1
  /// The encoders' (right, left) mean wheel speeds over the sample before each pose [rad/s],
  /// samples + 1 when the sensor has encoders, else empty.
  std::vector<Eigen::Vector2d> wheel_speeds;
  std::vector<Torques> torque;      ///< applied torques (tau_R, tau_L) [N m], samples
  std::vector<Torques> excitation;  ///< the PRBS part of `torque` (tau_R, tau_L), samples
  plant::Robot::Settings robot;     ///< the plant that made the data (for finite differences)
  plant::EngineSettings engine;     ///< with its engine

  [[nodiscard]] int samples() const { return static_cast<int>(torque.size()); }
  /// The first n samples (n + 1 poses) as a set of their own.
  [[nodiscard]] IdentificationData head(int n) const;
};

/// Simulates the excitation run. Deterministic in the settings. Throws std::invalid_argument.
[[nodiscard]] IdentificationData generate_data(const DataSettings& settings);

/// The data as the identifier learns from them through a real sensor (docs/robustness.md):
/// the poses moved back by the sensor's known delay, so that pose k is the pose of sample k
/// (the last `delay` torques, whose poses have not arrived, are dropped), then, when the pose is
/// noisy or lossy, replaced by their fixed-interval smoothing on the catalogue robot
/// (estimation::smooth_poses with the pose and the encoders). `state` keeps the true states of
/// the samples that remain. An ideal sensor's data come back as they are.
[[nodiscard]] IdentificationData condition_for_learning(
    const IdentificationData& data, const plant::SensorSettings& sensor,
    const estimation::EstimatorSettings& estimator);

/// Seed of the validation set for a training seed (another PRBS, other waypoints).
[[nodiscard]] constexpr std::uint64_t validation_seed(std::uint64_t training_seed) {
  return training::validation_seed(training_seed, 0x5DEECE66DULL);
}

}  // namespace anpc::ident
