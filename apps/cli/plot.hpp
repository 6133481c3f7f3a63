#pragma once
// `anpc plot RUN_DIR`: redraws the figures of a folder written by `track`, `identify` or `sweep`
// (which one, from its run.json), from its CSV file; for a track run also its report.html.

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "anpc/sim/closed_loop.hpp"

namespace anpc::cli {

std::function<void(const std::vector<std::string>&)> add_plot(CLI::App& app);

/// The samples of a trajectory.csv written by `track` (every column it writes).
[[nodiscard]] std::vector<sim::SampleRecord> read_trajectory_csv(const std::filesystem::path& path);

}  // namespace anpc::cli
