#pragma once
// Scenario files (YAML) <-> sim::Scenario, and the scenario as JSON for run records.
// Every key is documented in docs/scenarios.md.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "anpc/recipe/scenario_options.hpp"
#include "anpc/sim/scenario.hpp"
#include "io/yaml_reader.hpp"

namespace anpc::io {

/// The ranges of the scenario keys that a flag sets too (--ts, --duration, --transient): the file
/// and the flag check against the same one, so that the scenario.yaml a run writes reads back.
using recipe::kDurationRange;
using recipe::kSampleTimeRange;
using recipe::kTransientRange;

/// Reads a scenario file; unknown keys, wrong types and out-of-range values throw InputError
/// naming the file, the key and what was expected. Keys absent from the file keep the defaults
/// of `base` (by default the paper's lemniscate case), except the run's length: without
/// duration_s the run lasts one lap of the file's trajectory (a CSV trajectory: to its end).
[[nodiscard]] sim::Scenario load_scenario(const std::string& path,
                                          const sim::Scenario& base = sim::paper_lemniscate());

/// The same for a mapping already read (e.g. a variation in a study's suite file), named `name`
/// unless it has a `name:` key.
[[nodiscard]] sim::Scenario read_scenario(const YamlReader& mapping, const std::string& name,
                                          const sim::Scenario& base);

/// The keys load_scenario accepts in each mapping of a scenario file, by section: "top level",
/// "plant", "disturbance term", "torque_limits", "sensor", "sensor.encoders", "estimator",
/// "events" (one event) and "excitation": the keys of the section's option tables
/// (recipe/scenario_options.hpp) and those read by hand (tests/recipe/options_test.cpp compares
/// them with docs/scenarios.md).
struct ScenarioSection {
  std::string name;
  std::vector<std::string> keys;
};
[[nodiscard]] const std::vector<ScenarioSection>& scenario_sections();

/// The MJCF robot file at `path`, read whole (the library's MuJoCo plant parses it); throws
/// InputError, naming `what` (where the path came from), when it is a folder or cannot be read.
[[nodiscard]] plant::MujocoSettings read_mujoco_robot(const std::string& path,
                                                      const std::string& what);

/// A scenario by name or path: the code's built-ins "lemniscate" and "square", a file, or a
/// built-in file by name ("mujoco/lemniscate" is configs/mujoco/lemniscate.yaml of the tool's
/// install, io::builtin_or_file). A folder, or a name that is none of these, throws InputError
/// listing the built-in names.
[[nodiscard]] sim::Scenario scenario_by_name_or_file(const std::string& name_or_path);
/// The file of a scenario given by name or path, as scenario_by_name_or_file finds it; none for
/// the code's built-ins.
[[nodiscard]] std::optional<std::string> scenario_file(const std::string& name_or_path);

/// The resolved scenario as JSON (what run.json records; infinite limits are doubles, which a
/// JSON file writes as null).
[[nodiscard]] nlohmann::json to_json(const sim::Scenario& s);

/// JSON as YAML block style: numbers to the last digit (a double reads back bit for bit),
/// infinities as .inf, null members left out (an unset optional, whose default applies).
[[nodiscard]] std::string to_yaml(const nlohmann::json& j);

/// The resolved scenario as a scenario file, with `controller` (the `controller:` section,
/// io::controller_to_json) when given: load_scenario of it gives `s` back, and a file
/// trajectory's path is absolute so that the file can be read from anywhere.
[[nodiscard]] std::string scenario_yaml(const sim::Scenario& s,
                                        const nlohmann::json& controller = nullptr);

}  // namespace anpc::io
