#pragma once
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <optional>

#include "anpc/ident/metrics.hpp"
#include "anpc/ident/model.hpp"
#include "anpc/recipe/run.hpp"
#include "anpc/sim/closed_loop.hpp"
#include "anpc/sim/scenario.hpp"
#include "tool/controller_spec.hpp"

namespace anpc::tool {

struct TrackResult : recipe::Run {
  /// The controller's settings for records: its `controller:` section (io::controller_to_json)
  /// and the estimator it ran with, resolved from the scenario.
  nlohmann::json controller_json;
};

/// The check's figures for metrics.json; the warning of a check that is not usable, and that
/// warning on stderr.
[[nodiscard]] nlohmann::json to_json(const ident::PredictionCheck& c);
[[nodiscard]] std::string poor_identifier_warning(const ident::PredictionCheck& c);
void warn_poor_identifier(const ident::PredictionCheck& c);

using recipe::needs_trained_feedforward;
using recipe::needs_trained_identifier;

/// One closed-loop run of a scenario with a controller, recipe::run on the scenario's trajectory
/// (its file loaded): what `track`, `compare`, `sweep` and `reproduce` all do, so that their
/// numbers agree. Trains what `models` lacks (recipe::train_models).
[[nodiscard]] TrackResult run_track(const sim::Scenario& scenario, const ControllerSpec& spec,
                                    const TrainedModels& models = {});

/// The metrics.json of a run of `scenario`: the metrics, the controller, the scenario's name and
/// seed and the identifier's check (what `anpc track` writes, and anpc.track's metrics in
/// Python).
[[nodiscard]] nlohmann::json track_metrics_json(const TrackResult& result,
                                                const sim::Scenario& scenario);
/// Writes a run's folder as `anpc track` does (trajectory.csv, metrics.json, run.json from
/// `record` with the run's controller, loss and networks, scenario.yaml, the networks it trained,
/// and with `plots` the figures, with `report` report.html), after removing what an earlier run
/// left there (clear_outputs). `model_file` and `feedforward_file` name the networks given as
/// files (empty: trained).
void write_track_folder(const std::filesystem::path& out, const TrackResult& result,
                        const sim::Scenario& scenario, nlohmann::json record, bool plots,
                        bool report, const std::string& model_file = {},
                        const std::string& feedforward_file = {});
}  // namespace anpc::tool
