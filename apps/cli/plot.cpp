#include "cli/commands.hpp"

#include <cstdio>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "tool/common.hpp"
#include "tool/metrics_json.hpp"
#include "tool/paper_figures.hpp"
#include "tool/report_builder.hpp"

#include <fstream>
#include "io/error.hpp"
#include "io/table.hpp"
#include "nlohmann/json.hpp"
#include "plot/identification_figures.hpp"
#include "plot/track_figures.hpp"
#include "tool/run_record.hpp"
#include "tool/sweep.hpp"

namespace anpc::cli {

using namespace anpc::tool;

namespace {

struct PlotOptions {
  std::string dir;
  bool report = true;
};

nlohmann::json read_json_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw io::input_error(path.string(), "", "cannot read the file");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw io::input_error(path.string(), "", std::string("expected JSON: ") + e.what());
  }
}

plot::IdentificationCurves read_identification_csv(const std::filesystem::path& path,
                                                   const std::string& set) {
  const io::Table t = io::Table::read(path);
  const auto sets = t.text("set");
  std::map<std::string, std::vector<double>> c;
  for (const char* name : {"t", "tau_r_excitation", "tau_l_excitation", "tau_r", "tau_l", "x", "y",
                           "theta", "x_series_parallel", "y_series_parallel",
                           "theta_series_parallel", "x_parallel", "y_parallel", "theta_parallel"}) {
    c[name] = t.numbers(name);
  }
  plot::IdentificationCurves curves;
  curves.set = set;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    if (sets[i] != set) continue;
    curves.t_s.push_back(c["t"][i]);
    curves.excitation.emplace_back(c["tau_r_excitation"][i], c["tau_l_excitation"][i]);
    curves.torque.emplace_back(c["tau_r"][i], c["tau_l"][i]);
    curves.measured.emplace_back(c["x"][i], c["y"][i], c["theta"][i]);
    curves.series_parallel.emplace_back(c["x_series_parallel"][i], c["y_series_parallel"][i],
                                        c["theta_series_parallel"][i]);
    curves.parallel.emplace_back(c["x_parallel"][i], c["y_parallel"][i], c["theta_parallel"][i]);
  }
  if (curves.t_s.empty())
    throw io::input_error(path.string(), "", "no rows of the " + set + " set");
  return curves;
}

}  // namespace

std::function<void(const std::vector<std::string>&)> add_plot(CLI::App& app) {
  auto options = std::make_shared<PlotOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plot",
      "Redraw the figures of a folder written by track, identify or sweep into RUN_DIR/figures "
      "(and, for track, RUN_DIR/report.html)");
  cmd->add_option("run_dir", options->dir, "the run folder (with its run.json)")->required();
  cmd->add_flag("--report,!--no-report", options->report,
                "track runs: also write RUN_DIR/report.html (default on)");

  return [options](const std::vector<std::string>&) {
    const std::filesystem::path dir(options->dir);
    const nlohmann::json record = read_json_file(dir / "run.json");
    const std::string command = record.value("command", "");
    check_output_dir(dir / "figures", "plot:");
    std::vector<std::string> written;
    if (command == "track") {
      const auto samples = read_trajectory_csv(dir / "trajectory.csv");
      // A MuJoCo run's pictures need its robot file again; without it, the figures still.
      plant::EngineSettings engine;
      try {
        engine = engine_of_record(record);
      } catch (const io::InputError& e) {
        std::fprintf(stderr, "warning: no MuJoCo frames: %s\n", e.what());
      }
      written = write_track_outputs(dir, samples, record, options->report, engine);
    } else if (command == "identify") {
      written = plot::render_all(plot::identification_figures(read_identification_csv(
                                     dir / "identification.csv", "validation")),
                                 dir / "figures");
    } else if (command == "sweep") {
      written = plot::render_all(sweep_figures(read_sweep_csv(dir / "sweep.csv")), dir / "figures");
    } else {
      throw io::input_error((dir / "run.json").string(), "command",
                            "expected a run of track, identify or sweep, got '" + command + "'");
    }
    std::cout << "redrew " << written.size() << " figures of the " << command << " run in "
              << (dir / "figures").string()
              << (command == "track" && options->report
                      ? " and wrote " + (dir / "report.html").string()
                      : std::string())
              << "\n";
  };
}

}  // namespace anpc::cli
