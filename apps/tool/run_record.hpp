#pragma once
// What every command records next to its results: the tool's version, the command line, the
// seed and the resolved scenario, so that a run can be repeated exactly.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "anpc/sim/scenario.hpp"

namespace anpc::tool {

[[nodiscard]] nlohmann::json run_record(const std::string& command,
                                        const std::vector<std::string>& arguments,
                                        const sim::Scenario& scenario);

/// Writes `file` (a run's DIR/scenario.yaml): the resolved scenario, with `controller`
/// (io::controller_to_json) as its `controller:` section when given; `anpc track --scenario` of
/// it repeats the run.
void write_scenario(const std::filesystem::path& file, const sim::Scenario& scenario,
                    const nlohmann::json& controller = nullptr);

/// Writes JSON (indented, trailing newline) atomically.
void write_json(const std::filesystem::path& path, const nlohmann::json& j);

}  // namespace anpc::tool
