#pragma once
// A scenario: everything that defines an experiment, as plain data. The CLI reads it from YAML
// (docs/scenarios.md); the library only turns it into settings and objects.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "anpc/estimation/state_estimator.hpp"
#include "anpc/excitation/prbs.hpp"
#include "anpc/plant/robot.hpp"
#include "anpc/plant/sensor.hpp"
#include "anpc/sim/closed_loop.hpp"
#include "anpc/trajectory/trajectory.hpp"

namespace anpc::sim {

struct TrajectorySpec {
  enum class Kind { Lemniscate, Square, Circle, Line, File };
  Kind kind = Kind::Lemniscate;
  trajectory::LemniscateSettings lemniscate;
  trajectory::SquareSettings square;
  trajectory::CircleSettings circle;
  trajectory::LineSettings line;
  std::string file;  ///< kind File: a CSV with t,x,y[,theta]; the CLI loads it
};

[[nodiscard]] std::string_view to_string(TrajectorySpec::Kind kind);
/// "lemniscate", "square", "circle", "line", "file"; std::nullopt for anything else.
[[nodiscard]] std::optional<TrajectorySpec::Kind> trajectory_kind_from_string(std::string_view s);

struct Scenario {
  std::string name = "lemniscate";
  double sample_time_s = 0.5;
  std::optional<double> duration_s;  ///< default: one lap of the trajectory
  double transient_s = 10.0;
  /// The run stops as lost when the position error passes this [m] (infinity: never).
  double lost_position_error_m = 1.0;
  std::uint64_t seed = 1;
  TrajectorySpec trajectory;
  std::optional<Pose> initial_pose;  ///< default: the paper's for its cases, else q_r(0)
  /// The plant: parameters, disturbance, limits, events, drivetrain, accuracy. Only the plant
  /// has these; the controllers' model is recipe::ControllerSpec::nominal.
  plant::Robot::Settings robot;
  /// The catalogue robot of `robot` (the default), or a robot file in MuJoCo (use_mujoco_robot),
  /// which then takes `robot`'s disturbance, limits and events.
  plant::EngineSettings engine;
  /// A sample slipped when a wheel's contact point moved faster than this over the ground [m/s].
  double slip_threshold_mps = 0.01;
  plant::SensorSettings sensor;  ///< its seed is derived from `seed`
  excitation::PrbsSettings excitation;
  /// Every controller's state estimator: its kind (unset: the EKF when the sensor's pose is not
  /// ideal, else none) and the filter's process noise and initial uncertainty; the measurement
  /// noise, quantisation and delay are always the sensor's (estimator_settings()).
  std::optional<estimation::EstimatorKind> estimator_kind;
  estimation::EstimatorSettings estimator;
};

/// Makes `s` drive the robot file of `robot` in MuJoCo: its engine, its robot's parameters the
/// file's whole-robot figures (what events change, and the nominal model), and its torque limits
/// the tighter of its own and the file's actuator ranges. Throws std::invalid_argument for a bad
/// robot file (plant::describe_mujoco_robot).
void use_mujoco_robot(Scenario& s, plant::MujocoSettings robot);

/// What the model-based parts believe the robot is unless the controller says otherwise: the
/// catalogue robot (plant::Parameters{}, never a catalogue plant's own parameters, which differ
/// from it by design), or a MuJoCo robot file's whole-robot figures, which leave out the wheels'
/// inertia, the caster, the contacts and an offset centre of mass.
[[nodiscard]] plant::Parameters nominal_model(const Scenario& s);

/// The estimator a scenario's controllers use, resolved: the kind, the sensor's noise and delay,
/// the sample time and nominal_model(s) (recipe::ControllerSpec::apply_scenario gives it the
/// controller's nominal model instead).
[[nodiscard]] estimation::EstimatorSettings estimator_settings(const Scenario& s);

/// The paper's two cases (docs/paper-notes.md sec. 2 and sec. 8): the lemniscate for 50 s from
/// (0.75, -0.25, pi/2) and the square for 80 s from (0, -0.1, 0), both with the paper's
/// disturbance and Ts = 0.5 s.
[[nodiscard]] Scenario paper_lemniscate();
[[nodiscard]] Scenario paper_square();

/// Builds an analytic trajectory; throws std::invalid_argument for kind File (the caller loads
/// the file and builds a trajectory::Sampled).
[[nodiscard]] std::unique_ptr<trajectory::Trajectory> make_trajectory(const TrajectorySpec& spec);

/// The initial pose: the scenario's, else the paper's for the lemniscate and the square, else
/// the reference pose at t = 0.
[[nodiscard]] Pose initial_pose(const Scenario& s, const trajectory::Trajectory& reference);

/// The run length: the scenario's, else one lap of the reference.
[[nodiscard]] double duration(const Scenario& s, const trajectory::Trajectory& reference);

/// The most samples a run may have: 100 Hz for 2.8 hours, about 0.4 GB of records and a
/// trajectory.csv of about 0.3 GB.
inline constexpr double kMostSamples = 1e6;
/// Throws std::invalid_argument, with the figures, when `duration_s` at `sample_time_s` is more
/// than kMostSamples samples.
void require_sample_count(double duration_s, double sample_time_s);

/// Closed-loop settings from a scenario; the sensor seed is derived from the scenario's seed.
[[nodiscard]] ClosedLoopSettings closed_loop_settings(const Scenario& s,
                                                      const trajectory::Trajectory& reference);

}  // namespace anpc::sim
