#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <optional>

#include "anpc/ident/model.hpp"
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
/// The neural predictor uses `model`, or trains one with the defaults on the scenario's robot
/// (without its disturbance and events) when it is empty.
[[nodiscard]] TrackResult run_track(const sim::Scenario& scenario, const ControllerSpec& spec,
                                    const std::optional<ident::IdentifierModel>& model = {});

/// The identifier `track` trains when it is given no model: 1000 samples, the default form and
/// optimiser, seeded by the scenario's seed.
[[nodiscard]] ident::IdentifierModel default_identifier(const sim::Scenario& scenario);
}  // namespace anpc::cli
