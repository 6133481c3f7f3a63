#pragma once
// A scenario's `controller:` section (docs/scenarios.md) and its record in run.json and
// scenario.yaml, from the tables of recipe/options.hpp.

#include <nlohmann/json.hpp>

#include "anpc/recipe/controller_spec.hpp"
#include "io/yaml_reader.hpp"

namespace anpc::io {

/// Reads the `controller:` mapping over `spec`; throws InputError.
void read_controller(const YamlReader& r, recipe::ControllerSpec& spec);

/// Every key of the section, with the `kanayama` and `linear_mpc` mappings and, when it is not
/// the catalogue robot, `nominal_model`: read_controller of it gives `spec` back.
[[nodiscard]] nlohmann::json controller_to_json(const recipe::ControllerSpec& spec);

}  // namespace anpc::io
