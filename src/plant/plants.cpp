#include "anpc/plant/plants.hpp"

namespace anpc::plant {

std::unique_ptr<Plant> make_plant(const Robot::Settings& robot, const EngineSettings& engine) {
  if (engine.engine == Engine::Mujoco) return std::make_unique<MujocoPlant>(engine.mujoco, robot);
  return std::make_unique<Robot>(robot);
}

}  // namespace anpc::plant
