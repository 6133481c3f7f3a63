#include "anpc/plant/plants.hpp"

#include <stdexcept>

namespace anpc::plant {

std::unique_ptr<Plant> make_plant(const Robot::Settings& robot, const EngineSettings& engine) {
  if (engine.engine == Engine::Mujoco) return std::make_unique<MujocoPlant>(engine.mujoco, robot);
  if (engine.engine == Engine::Custom) {
    if (!engine.custom || !*engine.custom) {
      throw std::invalid_argument("a custom plant needs EngineSettings::custom, its factory");
    }
    std::unique_ptr<Plant> plant = (*engine.custom)(robot);
    if (!plant) throw std::invalid_argument("the custom plant's factory made no plant");
    return plant;
  }
  return std::make_unique<Robot>(robot);
}

}  // namespace anpc::plant
