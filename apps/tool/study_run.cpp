// A study's runs: every (variation, controller, seed) of a shard, a row of metrics each.
#include "tool/study.hpp"

#include <utility>

namespace anpc::tool {

std::vector<StudyRow> run_study(const Suite& suite, const Shard& shard, unsigned threads,
                                IdentifierCache& cache, const BatchProgress& progress) {
  std::vector<Job> jobs;
  struct Label {
    std::size_t variation, controller, seed;
  };
  std::vector<Label> labels;
  for (std::size_t v = 0; v < suite.variations.size(); ++v) {
    for (std::size_t c = 0; c < suite.controllers.size(); ++c) {
      for (std::size_t k = 0; k < suite.seeds.size(); ++k) {
        const std::size_t group = v * suite.seeds.size() + k;
        if (static_cast<int>(group % static_cast<std::size_t>(shard.count)) != shard.index)
          continue;
        Job job{suite.variations[v].scenario, suite.controllers[c].spec};
        job.scenario.seed = suite.seeds[k];
        jobs.push_back(std::move(job));
        labels.push_back({v, c, k});
      }
    }
  }
  const std::vector<TrackResult> results = run_batch(jobs, cache, progress, threads);
  std::vector<StudyRow> rows;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    rows.push_back({suite.variations[labels[i].variation].name,
                    suite.controllers[labels[i].controller].name, suite.seeds[labels[i].seed],
                    results[i].run.metrics});
  }
  return rows;
}

}  // namespace anpc::tool
