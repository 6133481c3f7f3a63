#pragma once
// The robot in MuJoCo (2.2.2, Debian's libmujoco-dev): wheel-ground contact, wheel inertia, a
// caster, slip; physics the controller was not derived from (docs/mujoco.md).
//
// A robot file (MJCF) follows one convention: a body `chassis` with a free joint, whose frame
// origin is the axle centre, forward +x, its left +y; hinge joints `right_wheel` (the wheel at -y)
// and `left_wheel` (at +y), each driven by one motor actuator, whose ctrlrange (times its gear)
// is the wheel's torque limit. Positive wheel speed rolls the robot forward.
//
// The paper's sign (eq. 9): a larger tau_L turns the robot counter-clockwise. On a physical robot
// a larger torque on the wheel at +y turns it clockwise, so the paper's "left" wheel is the one on
// the outside of a counter-clockwise turn, at -y. The plant therefore drives the file's
// `right_wheel` with the project's tau_L and `left_wheel` with tau_R, and reports the wheel
// angles and speeds in the same order, so that (tau_R, tau_L) turns this robot as it turns the
// catalogue robot (tests/plant/mujoco_plant_test.cpp).
//
// The library reads no file: the robot file's text comes in MujocoSettings (the tool reads it),
// and MuJoCo parses it from memory. A robot file must therefore be one self-contained file
// (no <include>, no meshes or textures from files).

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "anpc/plant/plant.hpp"
#include "anpc/plant/robot.hpp"

struct mjModel_;
struct mjData_;

namespace anpc::plant {

/// Which robot a run drives: the catalogue robot (eqs. 8-9), a MuJoCo robot file, or a plant of
/// the user's own (a robot, their simulator: EngineSettings::custom).
enum class Engine { Catalogue, Mujoco, Custom };
/// "catalogue", "mujoco", "custom".
[[nodiscard]] std::string_view to_string(Engine engine);
/// Catalogue or Mujoco ("custom" names code, which a file cannot give).
[[nodiscard]] std::optional<Engine> engine_from_string(std::string_view s);

/// Makes a plant of the user's own for the scenario's robot settings (its parameters are the
/// nominal model the controllers know; its disturbance, torque limits and events are the user's
/// to apply or not). Every plant of a run comes from it: the identification data, the closed
/// loop, the identifier's Jacobian check.
using PlantFactory = std::function<std::unique_ptr<Plant>(const Robot::Settings&)>;

struct MujocoSettings {
  std::string model_xml;                    ///< the MJCF text of the robot file
  std::string model_file;                   ///< the file's path, for messages and records
  std::string body = "chassis";             ///< the body with the free joint
  std::string right_joint = "right_wheel";  ///< the hinge of the wheel at -y
  std::string left_joint = "left_wheel";    ///< the hinge of the wheel at +y
  friend bool operator==(const MujocoSettings&, const MujocoSettings&) = default;
};

/// What a robot file says of the whole robot, in the catalogue's terms.
struct MujocoRobotDescription {
  /// The whole robot's mass, its yaw inertia about the vertical through the axle centre, the
  /// distance between the wheel centres and the wheel radius (of the wheels' first geom).
  Parameters parameters;
  /// Each wheel's actuator range times its gear (infinite when the actuator is not limited).
  TorqueLimits limits;
  double timestep_s = 0.0;  ///< the file's <option timestep>
  /// Horizontal offset of the whole robot's centre of mass ahead of the axle centre [m]: what
  /// the catalogue's model leaves out, with the wheels' inertia, the caster and the contacts.
  double centre_of_mass_ahead_m = 0.0;
};

/// Parses the robot file and checks the convention; throws std::invalid_argument naming the file
/// and saying what is wrong (MuJoCo's own message for an invalid file).
[[nodiscard]] MujocoRobotDescription describe_mujoco_robot(const MujocoSettings& settings);

/// Which plant a scenario drives and how: the engine, and the robot file when it is MuJoCo.
struct EngineSettings {
  Engine engine = Engine::Catalogue;
  MujocoSettings mujoco;
  /// For Engine::Custom (shared, so that settings copy; equal when it is the same factory).
  std::shared_ptr<const PlantFactory> custom;
  friend bool operator==(const EngineSettings&, const EngineSettings&) = default;
};

class MujocoPlant final : public Plant {
 public:
  /// The robot file of `settings`, with `robot`'s disturbance (a force along the heading and a
  /// yaw torque on the chassis: the whole robot's mass and yaw inertia times d_v and d_omega),
  /// torque limits (the tighter of them and the file's), and events (their mass and yaw inertia
  /// go to the chassis; an event may not change the wheel radius or separation). `robot`'s
  /// parameters, drivetrain and integration settings are the catalogue's and are not used.
  /// Throws std::invalid_argument as describe_mujoco_robot does, or for an event it cannot make.
  MujocoPlant(const MujocoSettings& settings, const Robot::Settings& robot);
  ~MujocoPlant() override;
  MujocoPlant(const MujocoPlant&) = delete;
  MujocoPlant& operator=(const MujocoPlant&) = delete;

  void reset(const PlantState& state, double t_s = 0.0) override;
  /// Whole MuJoCo steps fill the sample: the file's timestep, shortened where it does not divide
  /// ts_s. Allocation-free.
  Torques step(const Torques& tau_command, double ts_s,
               std::span<Pose> substep_poses = {}) override;
  [[nodiscard]] const PlantState& state() const override { return state_; }
  [[nodiscard]] Eigen::Vector2d wheel_speeds_radps() const override;
  [[nodiscard]] double time_s() const override { return time_s_; }
  [[nodiscard]] TorqueLimits torque_limits() const override { return limits_; }
  [[nodiscard]] double last_peak_slip_mps() const override { return peak_slip_mps_; }
  [[nodiscard]] PlantFault fault() const override { return fault_; }
  [[nodiscard]] int substeps_per_sample() const override { return 10; }

  [[nodiscard]] const MujocoRobotDescription& description() const { return description_; }
  /// MuJoCo's model and data, for rendering (the tool's pictures) and tests.
  [[nodiscard]] const mjModel_* model() const;
  [[nodiscard]] const mjData_* data() const;

 private:
  struct Sim;
  void settle();
  void apply_events_through(double t_s);
  void read_state();

  std::unique_ptr<Sim> sim_;
  MujocoRobotDescription description_;
  Robot::Settings robot_;
  TorqueLimits limits_;
  PlantState state_{};
  double time_s_ = 0.0;
  double peak_slip_mps_ = 0.0;
  PlantFault fault_ = PlantFault::None;
  std::size_t next_event_ = 0;
};

}  // namespace anpc::plant
