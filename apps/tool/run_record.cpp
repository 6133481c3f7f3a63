#include "tool/run_record.hpp"

#include "io/csv.hpp"
#include "io/scenario_yaml.hpp"

namespace anpc::tool {

nlohmann::json run_record(const std::string& command, const std::vector<std::string>& arguments,
                          const sim::Scenario& scenario) {
  return {{"tool", "anpc"},         {"version", ANPC_VERSION}, {"command", command},
          {"arguments", arguments}, {"seed", scenario.seed},   {"scenario", io::to_json(scenario)}};
}

void write_scenario(const std::filesystem::path& file, const sim::Scenario& scenario,
                    const nlohmann::json& controller) {
  io::write_file_atomically(file, io::scenario_yaml(scenario, controller));
}

void write_json(const std::filesystem::path& path, const nlohmann::json& j) {
  io::write_file_atomically(path, j.dump(2) + "\n");
}

}  // namespace anpc::tool
