#include "cli/reproduce.hpp"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>

#include "anpc/ident/metrics.hpp"
#include "cli/batch.hpp"
#include "cli/common.hpp"
#include "cli/flag_checks.hpp"
#include "cli/metrics_json.hpp"
#include "cli/parallel.hpp"
#include "cli/progress.hpp"
#include "cli/report_builder.hpp"
#include "cli/run_record.hpp"
#include "cli/sweep.hpp"
#include "io/controller_yaml.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/scenario_yaml.hpp"
#include "plot/identification_figures.hpp"
#include "plot/track_figures.hpp"

namespace anpc::cli {

namespace {

struct ReproduceOptions {
  std::string out = "out/reproduce";
  std::optional<std::uint64_t> seed;
  std::optional<std::string> robot;
  std::vector<double> q = ReproduceGrid{}.q;
  std::vector<double> r = ReproduceGrid{}.r;
};

constexpr int kStages = 5;

// The paper's tracking cases (section IV): each scenario at N = 1 and N = 5.
struct Case {
  std::string scenario;
  int horizon;
  [[nodiscard]] std::string id() const { return scenario + "-n" + std::to_string(horizon); }
};
const std::vector<Case> kCases{{"lemniscate", 1}, {"lemniscate", 5}, {"square", 1}, {"square", 5}};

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

// The figures of one scenario with the runs at each N overlaid (the desired curves once).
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

std::string seconds_text(double s) {
  std::ostringstream o;
  o.precision(2);
  o << std::fixed << s << " s";
  return o.str();
}

class Stages {
 public:
  explicit Stages(bool tty) : tty_(tty), bar_(std::cerr, tty) {}
  void begin(const std::string& name) {
    ++index_;
    name_ = "[" + std::to_string(index_) + "/" + std::to_string(kStages) + "] " + name;
    start_ = std::chrono::steady_clock::now();
    if (tty_) {
      bar_.update(name_, 0, 1, "");
    } else {
      std::cerr << name_ << "\n" << std::flush;
    }
  }
  void progress(int done, int total, const std::string& detail) {
    bar_.update(name_, done, total, detail);
  }
  double end(const std::string& detail) {
    const double s = elapsed();
    const std::string text = detail + " (" + seconds_text(s) + ")";
    if (tty_) {
      bar_.update(name_, 1, 1, text);  // the stage's line ends with what it did
      bar_.finish();
    } else {
      bar_.finish();
      std::cerr << name_ << ": done, " << text << "\n" << std::flush;
    }
    timings_.push_back({{"stage", name_}, {"seconds", s}});
    return s;
  }
  [[nodiscard]] double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  [[nodiscard]] const nlohmann::json& timings() const { return timings_; }

 private:
  bool tty_;
  ProgressBar bar_;
  int index_ = 0;
  std::string name_;
  std::chrono::steady_clock::time_point start_;
  nlohmann::json timings_ = nlohmann::json::array();
};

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
  for (const Case& c : kCases) {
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
  for (std::size_t i = kCases.size(); i < jobs.size(); ++i) {
    const auto& a = jobs[i].spec.anpc;
    rep.sweep_rows.push_back({jobs[i].scenario.name, a.q, a.r, a.horizon, jobs[i].scenario.seed,
                              rep.results[i].run.metrics});
  }
  rep.models = shared;
  return rep;
}

std::size_t reproduce_cases() { return kCases.size(); }

nlohmann::json reproduce_case_metrics(const Reproduction& rep, std::size_t i) {
  const sim::Scenario& s = rep.jobs[i].scenario;
  nlohmann::json metrics = metrics_to_json(rep.results[i].run.metrics, s.transient_s);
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

std::function<void(const std::vector<std::string>&)> add_reproduce(CLI::App& app) {
  auto options = std::make_shared<ReproduceOptions>();
  CLI::App* cmd = app.add_subcommand(
      "reproduce",
      "Reproduce the paper's section IV: identification, the lemniscate and the square at N = 1 "
      "and 5 with the disturbance, the Q/R sweep; writes every figure, OUT/results.json and "
      "OUT/report.html");
  ReproduceOptions& o = *options;
  cmd->add_option("--out", o.out, "output folder")->capture_default_str();
  cmd->add_option("--seed", o.seed, "seed of every random draw (default: the scenarios', 1)")
      ->check(non_negative_integer());
  add_robot_option(*cmd, o.robot);
  cmd->add_option("--q", o.q, "the sweep's weights Q [1/m^2], comma-separated")
      ->delimiter(',')
      ->check(positive())
      ->capture_default_str();
  cmd->add_option("--r", o.r, "the sweep's weights R [1/(N m)^2], comma-separated")
      ->delimiter(',')
      ->check(positive())
      ->capture_default_str();

  return [options](const std::vector<std::string>& args) {
    const ReproduceOptions& opt = *options;
    check_output_dir(opt.out);
    const auto wall_start = std::chrono::steady_clock::now();
    const std::filesystem::path out(opt.out);
    const std::filesystem::path figures_dir = out / "figures";
    io::make_output_dir(figures_dir);
    Stages stages(stderr_is_tty());

    const Reproduction rep =
        run_reproduce(opt.seed, opt.q, opt.r,
                      {[&stages](const std::string& name) { stages.begin(name); },
                       [&stages](int done, int total, const std::string& detail) {
                         stages.progress(done, total, detail);
                       },
                       [&stages](const std::string& detail) { stages.end(detail); }},
                      opt.robot);
    const sim::Scenario& lemniscate = rep.scenarios.at("lemniscate");
    const recipe::IdentificationSets& sets = rep.sets;
    const ident::IdentifierModel& model = rep.model;
    const ident::IdentificationMetrics& id_metrics = rep.id_metrics;
    const SweepGrid& grid = rep.grid;
    const std::vector<Job>& jobs = rep.jobs;
    const std::vector<TrackResult>& results = rep.results;
    const std::vector<SweepRow>& sweep_rows = rep.sweep_rows;
    const auto id_curves = plot::identification_curves("validation", sets.validation,
                                                       ident::predict(model, sets.validation));

    // 4. Figures, and each run's files as `track` and `sweep` write them (so `anpc plot` redraws
    //    them).
    stages.begin("figures");
    std::vector<plot::Figure> figures = plot::identification_figures(id_curves);
    for (const char* name : {"lemniscate", "square"}) {
      std::vector<int> horizons;
      std::vector<const sim::RunResult*> runs;
      for (std::size_t i = 0; i < kCases.size(); ++i) {
        if (kCases[i].scenario != name) continue;
        horizons.push_back(kCases[i].horizon);
        runs.push_back(&results[i].run);
      }
      for (auto& f : overlaid_track_figures(name, horizons, runs)) figures.push_back(std::move(f));
    }
    for (auto& f : sweep_figures(sweep_rows)) {
      f.name = "fig10_" + f.name;
      figures.push_back(std::move(f));
    }
    render_parallel(figures, figures_dir);
    for (std::size_t i = 0; i < kCases.size(); ++i) {
      const Case& c = kCases[i];
      const sim::Scenario& s = jobs[i].scenario;
      const std::filesystem::path dir = out / "runs" / c.id();
      io::make_output_dir(dir);
      io::write_file_atomically(dir / "trajectory.csv",
                                trajectory_csv(results[i].run.samples).str());
      write_json(dir / "metrics.json", reproduce_case_metrics(rep, i));
      // The record of the same run by `anpc track`.
      const std::vector<std::string> track_args{
          "track",  "--scenario",           c.scenario, "--horizon", std::to_string(c.horizon),
          "--seed", std::to_string(s.seed), "--out",    dir.string()};
      nlohmann::json record = run_record("track", track_args, s);
      record["controller"] = results[i].controller_json;
      record["part_of"] = "reproduce";
      record["lost"] = loss_to_json(results[i].run.metrics.lost);
      write_json(dir / "run.json", record);
      write_scenario(dir / "scenario.yaml", s, io::controller_to_json(results[i].spec));
    }
    {
      const std::filesystem::path dir = out / "sweep";
      io::make_output_dir(dir);
      io::write_file_atomically(dir / "sweep.csv", sweep_csv(sweep_rows));
      nlohmann::json record = run_record("sweep", args, lemniscate);
      record["grid"] = {
          {"q", grid.q}, {"r", grid.r}, {"horizon", grid.horizon}, {"seeds", grid.seeds}};
      record["part_of"] = "reproduce";
      write_json(dir / "run.json", record);
    }
    stages.end(std::to_string(figures.size()) + " figures (SVG and PNG) in " +
               figures_dir.string());

    // 5. results.json and report.html.
    stages.begin("report");
    report::Document doc;
    doc.title = "Reproduction of Al-Araji et al. 2011, section IV";
    nlohmann::json record = run_record("reproduce", args, lemniscate);
    record["controller"] = results[1].controller_json;
    doc.setup = report_setup(record);
    doc.setup.erase(std::remove_if(doc.setup.begin(), doc.setup.end(),
                                   [](const auto& e) { return e.first == "trajectory"; }),
                    doc.setup.end());
    doc.setup.emplace_back("cases",
                           "lemniscate (50 s) and square (80 s), N = 1 and N = 5, with the "
                           "paper's disturbance; the rest of the controller settings as "
                           "above");
    doc.setup.emplace_back("identifier fit (validation, parallel mode, 125 samples)", [&] {
      const Eigen::Vector3d& m = id_metrics.validation_mse_parallel;
      char text[96];
      std::snprintf(text, sizeof text, "MSE x %.2g m², y %.2g m², θ %.2g rad²", m.x(), m.y(),
                    m.z());
      return std::string(text);
    }());
    nlohmann::json cases = nlohmann::json::array();
    for (std::size_t i = 0; i < kCases.size(); ++i) {
      const sim::Scenario& s = jobs[i].scenario;
      doc.results.push_back(result_row(kCases[i].scenario, kCases[i].horizon, s.seed, s.transient_s,
                                       results[i].run.metrics, results[i].controller_json));
      cases.push_back(report::result_json(doc.results.back()));
      doc.animations.push_back(animation_of(
          kCases[i].id(), kCases[i].scenario + " at N = " + std::to_string(kCases[i].horizon),
          results[i].run.samples, io::to_json(s)));
    }
    const auto best = std::min_element(sweep_rows.begin(), sweep_rows.end(), [](auto& a, auto& b) {
      return a.metrics.mse.x() + a.metrics.mse.y() < b.metrics.mse.x() + b.metrics.mse.y();
    });
    std::ostringstream notes;
    notes << "The paper's MSE counts every sample, so the initial offset (0.25 m in y on the "
             "lemniscate) dominates it; the RMS after the transient and the control effort say "
             "how the tracking itself went. Weights are in metres, radians and N m.";
    if (best != sweep_rows.end()) {
      notes << " Sweep (lemniscate, N = 5): lowest position MSE at Q = " << best->q
            << ", R = " << best->r << ".";
    }
    doc.notes = notes.str();
    for (const auto& f : figures) {
      doc.figures.push_back({f.name, f.title, figures_dir / (f.name + ".svg")});
    }
    nlohmann::json sweep = nlohmann::json::array();
    for (const auto& row : sweep_rows) {
      nlohmann::json j = metrics_to_json(row.metrics, lemniscate.transient_s);
      j.update({{"q", row.q}, {"r", row.r}, {"horizon", row.horizon}, {"seed", row.seed}});
      sweep.push_back(j);
    }
    nlohmann::json figure_list = nlohmann::json::array();
    for (const auto& f : figures) {
      figure_list.push_back({{"name", f.name},
                             {"title", f.title},
                             {"svg", "figures/" + f.name + ".svg"},
                             {"png", "figures/" + f.name + ".png"}});
    }
    nlohmann::json results_json = record;
    results_json.erase("controller");
    results_json["cases"] = cases;
    results_json["identification"] = reproduce_identification_json(rep);
    results_json["sweep"] = {
        {"scenario", lemniscate.name},
        {"grid", {{"q", grid.q}, {"r", grid.r}, {"horizon", grid.horizon}, {"seeds", grid.seeds}}},
        {"runs", sweep}};
    results_json["figures"] = figure_list;
    results_json["threads"] = worker_count();
    io::write_file_atomically(out / "report.html", report::render_html(doc));
    stages.end("report.html and results.json");
    results_json["stages"] = stages.timings();
    results_json["wall_time_s"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    write_json(out / "results.json", results_json);

    std::printf("%-11s %2s %30s %30s %24s %10s %10s %s\n", "case", "N", "MSE x, y, theta",
                "paper's MSE", "ratio (ours/paper)", "effort", "rev. (run)", "tracking");
    std::vector<std::string> lost;
    for (const auto& row : doc.results) {
      const Pose& m = row.metrics.mse;
      const Pose ratio = row.paper_mse ? Pose(m.cwiseQuotient(*row.paper_mse)) : Pose(0, 0, 0);
      const Pose paper = row.paper_mse.value_or(Pose(0, 0, 0));
      const auto& loss = row.metrics.lost;
      char tracking[64] = "ok";
      if (loss) std::snprintf(tracking, sizeof tracking, "LOST at %g s", loss->t_s);
      std::printf(
          "%-11s %2d   %8.5f %8.5f %8.5f   %8.5f %8.5f %8.5f   %6.3f %6.3f %6.3f %10.4g %10d %s\n",
          row.scenario.c_str(), row.horizon, m.x(), m.y(), m.z(), paper.x(), paper.y(), paper.z(),
          ratio.x(), ratio.y(), ratio.z(), row.metrics.control_effort,
          row.metrics.velocity_reversals_whole_run, tracking);
      const std::string what = row.scenario + " N = " + std::to_string(row.horizon);
      if (loss) lost.push_back(what + ": " + sim::describe(*loss));
      warn_about_run(row.metrics, what);
    }
    std::size_t sweep_lost = 0;
    for (const auto& row : sweep_rows) sweep_lost += row.metrics.lost ? 1 : 0;
    std::printf("wrote %s/{report.html,results.json,figures/,runs/,sweep/} in %.1f s; %s\n",
                out.string().c_str(), results_json["wall_time_s"].get<double>(),
                lost.empty() ? "every case tracked to its end"
                             : (std::to_string(lost.size()) + " of " +
                                std::to_string(doc.results.size()) + " cases lost the robot")
                                   .c_str());
    if (sweep_lost > 0) {
      std::printf("the sweep: %zu of %zu runs lost the robot (sweep/sweep.csv)\n", sweep_lost,
                  sweep_rows.size());
    }
    if (!lost.empty()) {
      std::string message = "the paper's cases were not reproduced, tracking lost:";
      for (const auto& l : lost) message += " " + l + ";";
      message.pop_back();
      throw RunLost(message);
    }
  };
}

}  // namespace anpc::cli
