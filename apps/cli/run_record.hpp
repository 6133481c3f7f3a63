#pragma once
// What every command records next to its results: the tool's version, the command line, the
// seed and the resolved scenario, so that a run can be repeated exactly.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "anpc/sim/scenario.hpp"

namespace anpc::cli {

[[nodiscard]] nlohmann::json run_record(const std::string& command,
                                        const std::vector<std::string>& arguments,
                                        const sim::Scenario& scenario);

/// Writes JSON (indented, trailing newline) atomically.
void write_json(const std::filesystem::path& path, const nlohmann::json& j);

}  // namespace anpc::cli
