#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <optional>

#include "anpc/control/neural_feedforward.hpp"
#include "anpc/ident/metrics.hpp"
#include "anpc/ident/model.hpp"
#include "anpc/sim/closed_loop.hpp"
#include "anpc/sim/scenario.hpp"
#include "cli/controller_spec.hpp"

namespace anpc::cli {
/// `anpc track`: closed-loop tracking with a chosen controller; writes trajectory.csv,
/// metrics.json and run.json. Registers the subcommand; the returned function runs it.
std::function<void(const std::vector<std::string>&)> add_track(CLI::App& app);

/// The trained networks a run uses: given (model files) or trained for it.
struct TrainedModels {
  std::optional<ident::IdentifierModel> identifier;
  std::optional<control::FeedforwardModel> feedforward;
};

struct TrackResult {
  sim::RunResult run;
  ControllerSpec spec;             ///< with the scenario applied
  nlohmann::json controller_json;  ///< the settings, for records
  TrainedModels models;            ///< the networks it ran with
  /// How well the identifier it ran through predicts over the horizon, on the scenario's
  /// validation data (when it ran through one).
  std::optional<ident::PredictionCheck> identifier_check;
};

/// The check's figures for metrics.json, and its warning on stderr.
[[nodiscard]] nlohmann::json to_json(const ident::PredictionCheck& c);
void warn_poor_identifier(const ident::PredictionCheck& c);

/// Whether `spec` runs through a trained identifier (the neural predictor, or the neural
/// feedforward, which is trained through it).
[[nodiscard]] bool needs_trained_identifier(const ControllerSpec& spec);
[[nodiscard]] bool needs_trained_feedforward(const ControllerSpec& spec);

/// `given`, with what `spec` needs and `given` lacks trained with the defaults (the identifier
/// first, the feedforward through it), seeded by the scenario's seed.
[[nodiscard]] TrainedModels train_models(const sim::Scenario& scenario, const ControllerSpec& spec,
                                         TrainedModels given = {});

/// One closed-loop run of a scenario with a controller: what `track`, `compare`, `sweep` and
/// `reproduce` all do, so that their numbers agree. Trains what `models` lacks (train_models).
[[nodiscard]] TrackResult run_track(const sim::Scenario& scenario, const ControllerSpec& spec,
                                    const TrainedModels& models = {});
/// The same with only the identifier given.
[[nodiscard]] TrackResult run_track(const sim::Scenario& scenario, const ControllerSpec& spec,
                                    const std::optional<ident::IdentifierModel>& identifier);

/// The identifier `track` trains when it is given no model: 1000 samples, the default form and
/// optimiser, seeded by the scenario's seed.
[[nodiscard]] ident::IdentifierModel default_identifier(const sim::Scenario& scenario);

/// The feedforward `track` trains when it is given no model: the default training through a
/// fresh (unadapted) identifier of `identifier`, seeded by the scenario's seed.
[[nodiscard]] control::FeedforwardModel default_feedforward(
    const sim::Scenario& scenario, const ident::IdentifierModel& identifier);
}  // namespace anpc::cli
