#pragma once
// Many closed-loop runs at once (`sweep`, `reproduce`): each run is run_track, so that its numbers
// are those `anpc track` gives for the same settings and seed; the identifiers are trained once
// per robot and seed and shared; independent runs go to the machine's cores.

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "anpc/sim/scenario.hpp"
#include "tool/controller_spec.hpp"
#include "tool/parallel.hpp"
#include "tool/track.hpp"

namespace anpc::tool {

struct Job {
  sim::Scenario scenario;
  ControllerSpec spec;
};

/// Progress of a stage: `done` of `total` items. Called from one thread at a time.
using BatchProgress = std::function<void(const std::string& stage, int done, int total)>;

/// Equal for runs whose identifier and feedforward are the same: the robot, sensor, seed and the
/// step they learn at (recipe::at_prediction_step of `spec`), so that two sample times with one
/// prediction step share them and two prediction steps at one sample time do not.
[[nodiscard]] std::string identifier_key(const sim::Scenario& scenario, const ControllerSpec& spec);

/// The trained networks by identifier_key.
using IdentifierCache = std::map<std::string, TrainedModels>;

/// Runs every job (in parallel on `threads` threads), training first, also in parallel, the
/// networks the jobs need and `cache` lacks (train_models). results[i] belongs to jobs[i].
[[nodiscard]] std::vector<TrackResult> run_batch(const std::vector<Job>& jobs,
                                                 IdentifierCache& cache,
                                                 const BatchProgress& progress,
                                                 unsigned threads = worker_count());

}  // namespace anpc::tool
