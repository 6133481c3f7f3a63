#include "tool/reproduce.hpp"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>

#include "anpc/ident/metrics.hpp"
#include "io/controller_yaml.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/metrics_table.hpp"
#include "io/scenario_yaml.hpp"
#include "plot/identification_figures.hpp"
#include "plot/track_figures.hpp"
#include "tool/batch.hpp"
#include "tool/common.hpp"
#include "tool/metrics_json.hpp"
#include "tool/parallel.hpp"
#include "tool/progress.hpp"
#include "tool/report_builder.hpp"
#include "tool/run_record.hpp"
#include "tool/sweep.hpp"

namespace anpc::tool {

namespace {

// The paper's number of a track_figures figure ("fig11a"), or "" for a figure the paper has not.
std::string paper_number(const std::string& scenario, const std::string& figure) {
  const bool lemniscate = scenario == "lemniscate";
  const std::map<std::string, std::string> numbers{
      {"path", lemniscate ? "fig11a" : "fig14a"},
      {"orientation", lemniscate ? "fig11b" : "fig14b"},
      {"wheel_torques", lemniscate ? "fig12a" : "fig15a"},
      {"linear_angular_torques", lemniscate ? "fig12b" : "fig15b"},
      {"errors", lemniscate ? "fig13" : "fig16"}};
  const auto it = numbers.find(figure);
  return it == numbers.end() ? "" : it->second;
}

}  // namespace

std::vector<plot::Figure> overlaid_track_figures(const std::string& scenario,
                                                 const std::vector<int>& horizons,
                                                 const std::vector<const sim::RunResult*>& runs) {
  std::vector<plot::Figure> merged;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const auto figures = plot::track_figures(runs[r]->samples, scenario);
    for (std::size_t f = 0; f < figures.size(); ++f) {
      if (r == 0) {
        const std::string number = paper_number(scenario, figures[f].name);
        merged.push_back(figures[f]);
        merged[f].name = (number.empty() ? "" : number + "_") + scenario + "_" + figures[f].name;
        merged[f].title =
            scenario +
            " at N = 1 and N = 5: " + figures[f].title.substr(figures[f].title.find(": ") + 2) +
            (number.empty() ? std::string()
                            : " (" + number.substr(0, 3) + ". " + number.substr(3) + ")");
        merged[f].series.clear();
      }
      for (const auto& s : figures[f].series) {
        const bool desired = s.title.rfind("desired", 0) == 0;
        if (desired && r > 0) continue;
        plot::Series copy = s;
        if (!desired) copy.title = "N = " + std::to_string(horizons[r]) + ": " + s.title;
        copy.dash = desired ? "2" : (r == 0 ? "" : "4");
        merged[f].series.push_back(std::move(copy));
      }
    }
  }
  return merged;
}

namespace {
nlohmann::json pose3(const Eigen::Vector3d& v) { return pose_json(Pose(v)); }
}  // namespace

Reproduction run_reproduce(const std::optional<std::uint64_t>& seed, const std::vector<double>& q,
                           const std::vector<double>& r, const ReproduceStages& stages_in,
                           const std::optional<std::string>& robot) {
  // Stages without a listener do nothing.
  ReproduceStages stages = stages_in;
  if (!stages.begin) stages.begin = [](const std::string&) {};
  if (!stages.progress) stages.progress = [](int, int, const std::string&) {};
  if (!stages.end) stages.end = [](const std::string&) {};
  Reproduction rep;
  auto& scenarios = rep.scenarios;
  for (const char* name : {"lemniscate", "square"}) {
    sim::Scenario s = io::scenario_by_name_or_file(name);
    if (robot) use_robot_file(s, *robot);
    if (seed) s.seed = *seed;
    scenarios[name] = s;
  }
  const sim::Scenario& lemniscate = scenarios["lemniscate"];

  // 1. The identifier of the lemniscate's robot, with its figures; shared by every run whose
  //    robot and seed are the same.
  stages.begin("identification");
  IdentifierCache cache;
  rep.sets = recipe::identification_sets(lemniscate);
  rep.model =
      recipe::train_identifier(lemniscate, rep.sets, [&stages](const ident::TrainingProgress& p) {
        std::ostringstream detail;
        detail.precision(3);
        detail << (p.phase == ident::TrainingPhase::SeriesParallel ? "series-parallel" : "parallel")
               << " loss " << std::scientific << p.training_loss;
        stages.progress(p.epoch, p.epochs, detail.str());
      });
  const ident::IdentifierModel& model = rep.model;
  rep.id_metrics = ident::evaluate(model, rep.sets.training, rep.sets.validation);
  const ident::IdentificationMetrics& id_metrics = rep.id_metrics;
  stages.end("validation MSE parallel (" + [&] {
    std::ostringstream s;
    s.precision(2);
    s << std::scientific << id_metrics.validation_mse_parallel.x() << ", "
      << id_metrics.validation_mse_parallel.y() << ", " << id_metrics.validation_mse_parallel.z();
    return s.str();
  }() + ")");

  // 2. The feedforward: the neural one is trained through the identifier (fig. 6) when the
  //    controller uses it; the model inverse needs no training.
  stages.begin("feedforward training");
  const ControllerSpec base_spec = controller_spec_from("lemniscate");
  TrainedModels& shared = cache[identifier_key(lemniscate, base_spec)];
  shared.identifier = model;
  if (needs_trained_feedforward(base_spec)) {
    shared.feedforward = recipe::train_feedforward(
        lemniscate, model, [&stages](const learning::FeedforwardTrainingProgress& p) {
          std::ostringstream detail;
          detail.precision(3);
          detail << "loss " << std::scientific << p.training_loss << "  validation "
                 << p.validation_loss;
          stages.progress(p.epoch, p.epochs, detail.str());
        });
    stages.end("neural feedforward trained through the identifier");
  } else {
    stages.end("feedforward: " + std::string(to_string(base_spec.feedforward)) +
               ", nothing to train");
  }

  // 3. The tracking cases and the sweep, all independent: one batch on every core.
  std::vector<Job>& jobs = rep.jobs;
  for (const ReproduceCase& c : reproduce_case_list()) {
    Job job{scenarios[c.scenario], controller_spec_from(c.scenario)};
    job.spec.kind = ControllerKind::Anpc;
    job.spec.anpc.horizon = c.horizon;
    jobs.push_back(std::move(job));
  }
  rep.grid = SweepGrid{q, r, {5}, {lemniscate.seed}};
  for (Job& j : sweep_jobs(lemniscate, base_spec, rep.grid)) jobs.push_back(std::move(j));
  stages.begin("tracking and Q/R sweep");
  rep.results = run_batch(jobs, cache, [&stages](const std::string& what, int done, int total) {
    stages.progress(done, total, what);
  });
  stages.end(std::to_string(jobs.size()) + " closed-loop runs on " +
             std::to_string(worker_count()) + " threads");
  for (std::size_t i = reproduce_case_list().size(); i < jobs.size(); ++i) {
    const auto& a = jobs[i].spec.anpc;
    rep.sweep_rows.push_back({jobs[i].scenario.name, a.q, a.r, a.horizon, jobs[i].scenario.seed,
                              rep.results[i].run.metrics});
  }
  rep.models = shared;
  return rep;
}

const std::vector<ReproduceCase>& reproduce_case_list() {
  static const std::vector<ReproduceCase> cases{
      {"lemniscate", 1}, {"lemniscate", 5}, {"square", 1}, {"square", 5}};
  return cases;
}

std::size_t reproduce_cases() { return reproduce_case_list().size(); }

nlohmann::json reproduce_case_metrics(const Reproduction& rep, std::size_t i) {
  const sim::Scenario& s = rep.jobs[i].scenario;
  nlohmann::json metrics = io::metrics_to_json(rep.results[i].run.metrics, s.transient_s);
  metrics["controller"] = rep.results[i].controller_json;
  metrics["scenario"] = s.name;
  metrics["seed"] = s.seed;
  return metrics;
}

nlohmann::json reproduce_identification_json(const Reproduction& rep) {
  const ident::IdentificationMetrics& m = rep.id_metrics;
  return {{"train_mse_series_parallel", pose3(m.train_mse_series_parallel)},
          {"train_mse_parallel", pose3(m.train_mse_parallel)},
          {"validation_mse_series_parallel", pose3(m.validation_mse_series_parallel)},
          {"validation_mse_parallel", pose3(m.validation_mse_parallel)},
          {"window_samples", ident::kPaperWindow}};
}

}  // namespace anpc::tool
