#include <chrono>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/flag_checks.hpp"
#include "cli/scenario_options.hpp"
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
#include "tool/progress.hpp"
#include "tool/report_builder.hpp"
#include "tool/reproduce.hpp"
#include "tool/run_record.hpp"

namespace anpc::cli {

using namespace anpc::tool;

namespace {
struct ReproduceOptions {
  std::string out = "out/reproduce";
  std::optional<std::uint64_t> seed;
  std::optional<std::string> robot;
  std::vector<double> q = ReproduceGrid{}.q;
  std::vector<double> r = ReproduceGrid{}.r;
};

constexpr int kStages = 5;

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
}  // namespace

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
      for (std::size_t i = 0; i < reproduce_case_list().size(); ++i) {
        if (reproduce_case_list()[i].scenario != name) continue;
        horizons.push_back(reproduce_case_list()[i].horizon);
        runs.push_back(&results[i].run);
      }
      for (auto& f : overlaid_track_figures(name, horizons, runs)) figures.push_back(std::move(f));
    }
    for (auto& f : sweep_figures(sweep_rows)) {
      f.name = "fig10_" + f.name;
      figures.push_back(std::move(f));
    }
    render_parallel(figures, figures_dir);
    for (std::size_t i = 0; i < reproduce_case_list().size(); ++i) {
      const ReproduceCase& c = reproduce_case_list()[i];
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
    for (std::size_t i = 0; i < reproduce_case_list().size(); ++i) {
      const sim::Scenario& s = jobs[i].scenario;
      doc.results.push_back(result_row(reproduce_case_list()[i].scenario,
                                       reproduce_case_list()[i].horizon, s.seed, s.transient_s,
                                       results[i].run.metrics, results[i].controller_json));
      cases.push_back(report::result_json(doc.results.back()));
      doc.animations.push_back(animation_of(reproduce_case_list()[i].id(),
                                            reproduce_case_list()[i].scenario + " at N = " +
                                                std::to_string(reproduce_case_list()[i].horizon),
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
      nlohmann::json j = io::metrics_to_json(row.metrics, lemniscate.transient_s);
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
