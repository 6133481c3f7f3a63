#pragma once
// Many closed-loop runs at once (`sweep`, `reproduce`): each run is run_track, so that its numbers
// are those `anpc track` gives for the same settings and seed; the identifiers are trained once
// per robot and seed and shared; independent runs go to the machine's cores.

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "anpc/control/neural_feedforward.hpp"
#include "anpc/ident/data.hpp"
#include "anpc/ident/model.hpp"
#include "anpc/ident/training.hpp"
#include "anpc/learning/feedforward_training.hpp"
#include "anpc/sim/scenario.hpp"
#include "cli/controller_spec.hpp"
#include "cli/track.hpp"

namespace anpc::cli {

struct Job {
  sim::Scenario scenario;
  ControllerSpec spec;
};

/// Progress of a stage: `done` of `total` items. Called from one thread at a time.
using BatchProgress = std::function<void(const std::string& stage, int done, int total)>;

/// The data default_identifier trains on (the scenario's robot without its disturbance and
/// events, 1000 samples, training and validation seeds from the scenario's).
struct IdentificationSets {
  ident::IdentificationData training, validation;
};
[[nodiscard]] IdentificationSets identification_sets(const sim::Scenario& scenario);
/// The validation set of identification_sets alone.
[[nodiscard]] ident::IdentificationData validation_set(const sim::Scenario& scenario);

/// default_identifier(scenario), trained on `sets`, reporting every epoch to `progress`.
[[nodiscard]] ident::IdentifierModel train_identifier(const sim::Scenario& scenario,
                                                      const IdentificationSets& sets,
                                                      const ident::ProgressCallback& progress);

/// default_feedforward(scenario, identifier), reporting its validation checks to `progress`.
[[nodiscard]] control::FeedforwardModel train_feedforward_model(
    const sim::Scenario& scenario, const ident::IdentifierModel& identifier,
    const learning::FeedforwardProgressCallback& progress);

/// Equal for scenarios whose default identifier and feedforward are the same (robot, sensor, Ts,
/// seed).
[[nodiscard]] std::string identifier_key(const sim::Scenario& scenario);

/// The trained networks by identifier_key.
using IdentifierCache = std::map<std::string, TrainedModels>;

/// Runs every job (in parallel), training first, also in parallel, the networks the jobs need
/// and `cache` lacks (train_models). results[i] belongs to jobs[i].
[[nodiscard]] std::vector<TrackResult> run_batch(const std::vector<Job>& jobs,
                                                 IdentifierCache& cache,
                                                 const BatchProgress& progress);

}  // namespace anpc::cli
