#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "anpc/sim/closed_loop.hpp"
#include "anpc/sim/scenario.hpp"
#include "cli/controller_spec.hpp"

namespace anpc::cli {
/// `anpc track`: closed-loop tracking with a chosen controller; writes trajectory.csv,
/// metrics.json and run.json. Registers the subcommand; the returned function runs it.
std::function<void(const std::vector<std::string>&)> add_track(CLI::App& app);

struct TrackResult {
  sim::RunResult run;
  ControllerSpec spec;             ///< with the scenario applied
  nlohmann::json controller_json;  ///< the settings, for records
};

/// One closed-loop run of a scenario with a controller: what `track`, `compare`, `sweep` and
/// `reproduce` all do, so that their numbers agree.
[[nodiscard]] TrackResult run_track(const sim::Scenario& scenario, const ControllerSpec& spec);
}  // namespace anpc::cli
