// A study's runs: every (variation, controller, seed) of a shard, a row of metrics each.
#include "tool/study.hpp"

#include <utility>

#include "tool/common.hpp"

namespace anpc::tool {

namespace {

StudyRow row_of(const std::string& scenario, const std::string& controller, std::uint64_t seed,
                const sim::Metrics& m) {
  StudyRow r;
  r.scenario = scenario;
  r.controller = controller;
  r.seed = seed;
  r.lost = m.lost.has_value();
  r.tracking_lost_at_s = m.lost ? m.lost->t_s : kNaN;
  r.mse = m.mse;
  r.rms_after = m.rms_after_transient;
  r.max_after_position_m = m.max_position_error_at_samples_after_transient_m;
  r.velocity_reversals = m.velocity_reversals_whole_run;
  r.velocity_reversals_after_transient = m.velocity_reversals_after_transient;
  r.peak_speed_mps = m.peak_speed_mps;
  r.control_effort = m.control_effort;
  r.motion_limited_samples = m.motion_limited_samples;
  r.max_iteration_steps = m.status_counts[static_cast<std::size_t>(Status::MaxIterations)];
  r.samples = m.samples;
  r.step_us_median = m.compute_us_median;
  return r;
}

}  // namespace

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
    rows.push_back(row_of(suite.variations[labels[i].variation].name,
                          suite.controllers[labels[i].controller].name, suite.seeds[labels[i].seed],
                          results[i].run.metrics));
  }
  return rows;
}

}  // namespace anpc::tool
