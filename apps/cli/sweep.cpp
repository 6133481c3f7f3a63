#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/commands.hpp"
#include "cli/flag_checks.hpp"
#include "cli/scenario_options.hpp"
#include "cli/track_options.hpp"
#include "io/controller_yaml.hpp"
#include "io/csv.hpp"
#include "plot/track_figures.hpp"
#include "tool/common.hpp"
#include "tool/controller_spec.hpp"
#include "tool/parallel.hpp"
#include "tool/progress.hpp"
#include "tool/run_record.hpp"
#include "tool/sweep.hpp"

namespace anpc::cli {

using namespace anpc::tool;

namespace {
struct SweepOptions {
  ScenarioOptions scenario;
  ControllerOptions controller;  // the flags other than Q, R and N
  std::vector<double> q{0.01, 1, 100};
  std::vector<double> r{0.001, 0.1, 10};
  std::vector<int> horizon;
  std::vector<std::uint64_t> seeds;
  bool plots = true;
};
}  // namespace

std::function<void(const std::vector<std::string>&)> add_sweep(CLI::App& app) {
  auto options = std::make_shared<SweepOptions>();
  CLI::App* cmd = app.add_subcommand(
      "sweep",
      "Run the predictive controller over a grid of Q, R, N and seeds (fig. 10); writes "
      "OUT/sweep.csv (one row per run), OUT/run.json and OUT/figures");
  SweepOptions& o = *options;
  o.scenario.add_to(*cmd, "out/sweep", true);
  cmd->add_option("--q", o.q, "weights Q on the position errors [1/m^2], comma-separated")
      ->delimiter(',')
      ->check(non_negative())
      ->capture_default_str();
  cmd->add_option("--r", o.r, "weights R on the feedback torques [1/(N m)^2], comma-separated")
      ->delimiter(',')
      ->check(non_negative())
      ->capture_default_str();
  cmd->add_option("--horizon,-N", o.horizon,
                  "prediction horizons N, comma-separated (default: the scenario's)")
      ->delimiter(',')
      ->check(integer_in(1, 50));
  cmd->add_option("--seeds", o.seeds, "seeds, comma-separated (default: the scenario's)")
      ->delimiter(',')
      ->check(non_negative_integer());
  // Every other controller flag of track; Q, R and N are the grid.
  o.controller.add_to(*cmd, {"kind", "q", "r", "horizon"}, false);
  cmd->add_flag("--plots,!--no-plots", o.plots,
                "draw the figures into OUT/figures (gnuplot; default on)");

  return [options](const std::vector<std::string>& args) {
    const SweepOptions& opt = *options;
    check_output_dir(opt.scenario.out);
    const sim::Scenario s = opt.scenario.resolve(sim::paper_lemniscate());
    ControllerSpec spec = controller_spec_from(opt.scenario.scenario);
    opt.controller.apply_to(spec);
    const SweepGrid grid = complete_grid({opt.q, opt.r, opt.horizon, opt.seeds}, s, spec);

    IdentifierCache cache;
    ProgressBar bar(std::cerr, stderr_is_tty());
    const std::vector<SweepRow> rows =
        run_sweep(s, spec, grid, cache, [&bar](const std::string& stage, int done, int total) {
          bar.update("sweep: " + stage, done, total, "");
        });
    bar.finish();

    const std::filesystem::path out(opt.scenario.out);
    clear_outputs(out, {"sweep.csv", "run.json", "scenario.yaml", kFigureSvgs, kFigurePngs});
    io::make_output_dir(out);
    io::write_file_atomically(out / "sweep.csv", sweep_csv(rows));
    nlohmann::json record = run_record("sweep", args, s);
    record["grid"] = {
        {"q", grid.q}, {"r", grid.r}, {"horizon", grid.horizon}, {"seeds", grid.seeds}};
    record["runs"] = rows.size();
    record["threads"] = worker_count();
    write_json(out / "run.json", record);
    write_scenario(out / "scenario.yaml", s, io::controller_to_json(spec));
    if (opt.plots) plot::render_all(sweep_figures(rows), out / "figures");

    std::printf("%-10s %-10s %3s %6s %12s %12s %12s %10s %10s %s\n", "Q", "R", "N", "seed", "MSE x",
                "MSE y", "MSE theta", "effort", "reversals", "tracking");
    std::size_t lost = 0;
    for (const auto& row : rows) {
      const auto& m = row.metrics;
      char tracking[64] = "ok";
      if (m.lost) std::snprintf(tracking, sizeof tracking, "LOST at %g s", m.lost->t_s);
      std::printf("%-10g %-10g %3d %6llu %12.5g %12.5g %12.5g %10.4g %10d %s\n", row.q, row.r,
                  row.horizon, static_cast<unsigned long long>(row.seed), m.mse.x(), m.mse.y(),
                  m.mse.z(), m.control_effort, m.velocity_reversals_whole_run, tracking);
      if (m.lost) ++lost;
      char what[128];
      std::snprintf(what, sizeof what, "Q %g R %g N %d seed %llu", row.q, row.r, row.horizon,
                    static_cast<unsigned long long>(row.seed));
      warn_about_run(m, what);
    }
    std::cout << "wrote " << out.string() << "/{sweep.csv,run.json,scenario.yaml"
              << (opt.plots ? ",figures/" : "") << "} (" << rows.size() << " runs on "
              << worker_count() << " threads; "
              << (lost == 0 ? std::string("every run tracked to its end")
                            : std::to_string(lost) + " of " + std::to_string(rows.size()) +
                                  " runs lost the robot")
              << ")\n";
  };
}

}  // namespace anpc::cli
