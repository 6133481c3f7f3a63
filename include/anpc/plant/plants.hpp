#pragma once
// The plant a scenario drives: the catalogue robot, the robot file in MuJoCo, or the user's own.

#include <memory>

#include "anpc/plant/mujoco_plant.hpp"
#include "anpc/plant/plant.hpp"
#include "anpc/plant/robot.hpp"

namespace anpc::plant {

/// The catalogue robot of `robot`; for Engine::Mujoco, the robot file with `robot`'s
/// disturbance, torque limits and events (MujocoPlant); for Engine::Custom, what the engine's
/// factory makes of `robot`. Throws std::invalid_argument.
[[nodiscard]] std::unique_ptr<Plant> make_plant(const Robot::Settings& robot,
                                                const EngineSettings& engine);

}  // namespace anpc::plant
