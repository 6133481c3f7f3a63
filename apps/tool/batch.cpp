#include "tool/batch.hpp"

#include <mutex>

#include "anpc/ident/identifier.hpp"
#include "io/scenario_yaml.hpp"
#include "tool/parallel.hpp"

namespace anpc::tool {

std::string identifier_key(const sim::Scenario& scenario, const ControllerSpec& spec) {
  const nlohmann::json j = io::to_json(recipe::at_prediction_step(scenario, spec));
  nlohmann::json key;
  for (const char* k : {"plant", "sensor", "estimator", "sample_time_s", "seed", "torque_limits"}) {
    if (j.contains(k)) key[k] = j[k];
  }
  return key.dump();
}

namespace {
// The models trained for `key` so far (none yet: empty), without copying them.
const TrainedModels& cached_models(const IdentifierCache& cache, const std::string& key) {
  static const TrainedModels none;
  const auto it = cache.find(key);
  return it == cache.end() ? none : it->second;
}
}  // namespace

std::vector<TrackResult> run_batch(const std::vector<Job>& jobs, IdentifierCache& cache,
                                   const BatchProgress& progress, unsigned threads) {
  std::mutex mutex;  // guards `progress` and the counters
  // Per robot and seed, one job that needs the most (the feedforward needs the identifier).
  std::map<std::string, const Job*> to_train;
  auto needs = [](const ControllerSpec& spec, const TrainedModels& have) {
    return (needs_trained_identifier(spec) && !have.identifier) ||
           (needs_trained_feedforward(spec) && !have.feedforward);
  };
  for (const Job& job : jobs) {
    const std::string key = identifier_key(job.scenario, job.spec);
    if (!needs(job.spec, cached_models(cache, key))) continue;
    auto& chosen = to_train[key];
    if (!chosen ||
        (needs_trained_feedforward(job.spec) && !needs_trained_feedforward(chosen->spec)))
      chosen = &job;
  }
  if (!to_train.empty()) {
    std::vector<std::pair<std::string, const Job*>> work(to_train.begin(), to_train.end());
    std::vector<TrainedModels> trained(work.size());
    int done = 0;
    const int total = static_cast<int>(work.size());
    if (progress) progress("training networks", 0, total);
    parallel_for(work.size(), threads, [&](std::size_t i) {
      ControllerSpec spec = work[i].second->spec;
      spec.apply_scenario(work[i].second->scenario);
      trained[i] =
          recipe::train_models(work[i].second->scenario, spec, cached_models(cache, work[i].first));
      const std::lock_guard lock(mutex);
      if (progress) progress("training networks", ++done, total);
    });
    for (std::size_t i = 0; i < work.size(); ++i) cache[work[i].first] = std::move(trained[i]);
  }

  std::vector<TrackResult> results(jobs.size());
  int done = 0;
  const int total = static_cast<int>(jobs.size());
  if (progress) progress("closed-loop runs", 0, total);
  parallel_for(jobs.size(), threads, [&](std::size_t i) {
    const Job& job = jobs[i];
    results[i] = run_track(job.scenario, job.spec,
                           cached_models(cache, identifier_key(job.scenario, job.spec)));
    const std::lock_guard lock(mutex);
    if (progress) progress("closed-loop runs", ++done, total);
  });
  return results;
}

}  // namespace anpc::tool
