#include "tool/controller_spec.hpp"

#include "io/controller_yaml.hpp"
#include "io/scenario_yaml.hpp"
#include "io/yaml_reader.hpp"

namespace anpc::tool {

ControllerSpec controller_spec_from(const std::string& scenario_name_or_file) {
  ControllerSpec spec = recipe::tuned_controller();
  if (scenario_name_or_file.empty()) return spec;
  const std::optional<std::string> file = io::scenario_file(scenario_name_or_file);
  if (!file) return spec;
  const io::YamlReader root = io::YamlReader::load_file(*file);
  if (root.has("controller")) io::read_controller(root.child("controller"), spec);
  return spec;
}

}  // namespace anpc::tool
