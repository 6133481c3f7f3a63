#include "cli/plot.hpp"

#include <cstdio>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "cli/common.hpp"
#include "cli/metrics_json.hpp"
#include "cli/paper_figures.hpp"
#include "cli/report_builder.hpp"

#include <fstream>
#include "cli/run_record.hpp"
#include "cli/sweep.hpp"
#include "io/error.hpp"
#include "io/table.hpp"
#include "nlohmann/json.hpp"
#include "plot/identification_figures.hpp"
#include "plot/track_figures.hpp"

namespace anpc::cli {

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

std::vector<sim::SampleRecord> read_trajectory_csv(const std::filesystem::path& path) {
  const io::Table t = io::Table::read(path);
  // Columns an older trajectory.csv lacks: their defaults are below.
  const std::set<std::string> optional{"v_r",         "omega_r",     "motion_limited",
                                       "x_estimated", "y_estimated", "theta_estimated",
                                       "slip_speed"};
  // Every column trajectory_csv writes (its header, from a table without rows).
  std::map<std::string, std::vector<double>> c;
  std::istringstream header(trajectory_csv({}).str());
  for (std::string name; std::getline(header, name, ',');) {
    if (!name.empty() && name.back() == '\n') name.pop_back();
    if (optional.count(name) > 0 && !t.has(name)) continue;
    c[name] = t.numbers(name);
  }
  const bool has_reference_velocity = c.count("v_r") > 0 && c.count("omega_r") > 0;
  const bool has_estimated =
      c.count("x_estimated") > 0 && c.count("y_estimated") > 0 && c.count("theta_estimated") > 0;
  const bool has_motion_limited = c.count("motion_limited") > 0;
  std::vector<sim::SampleRecord> samples(t.rows());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    sim::SampleRecord& r = samples[i];
    r.t_s = c["t"][i];
    r.reference = Pose(c["x_r"][i], c["y_r"][i], c["theta_r"][i]);
    if (has_reference_velocity) r.reference_velocity = {c["v_r"][i], c["omega_r"][i]};
    r.state.x_m = c["x"][i];
    r.state.y_m = c["y"][i];
    r.state.theta_rad = c["theta"][i];
    r.state.v_mps = c["v"][i];
    r.state.omega_radps = c["omega"][i];
    r.measured = Pose(c["x_measured"][i], c["y_measured"][i], c["theta_measured"][i]);
    r.estimated = has_estimated
                      ? Pose(c["x_estimated"][i], c["y_estimated"][i], c["theta_estimated"][i])
                      : r.measured;
    r.tau = Torques(c["tau_r"][i], c["tau_l"][i]);
    r.tau_ref = Torques(c["tau_ref_r"][i], c["tau_ref_l"][i]);
    r.tau_feedback = Torques(c["tau_fb_r"][i], c["tau_fb_l"][i]);
    r.error = Pose(c["e_x"][i], c["e_y"][i], c["e_theta"][i]);
    r.iterations = static_cast<int>(c["iterations"][i]);
    const int status = static_cast<int>(c["status"][i]);
    if (status < 0 || status > static_cast<int>(Status::InvalidInput)) {
      throw io::input_error(
          path.string(), "",
          "line " + std::to_string(i + 2) + ": unknown status " + std::to_string(status));
    }
    r.status = static_cast<Status>(status);
    if (has_motion_limited) {
      const double limited = c["motion_limited"][i];
      if (limited != 0 && limited != 1) {
        throw io::input_error(path.string(), "",
                              "line " + std::to_string(i + 2) +
                                  ", column 'motion_limited': expected 0 or 1, got " +
                                  std::to_string(limited));
      }
      r.motion_limited = limited == 1;
    }
    r.compute_us = c["compute_us"][i];
    if (c.count("slip_speed") > 0) r.slip_speed_mps = c["slip_speed"][i];
    r.max_position_error_between_m = c["max_position_error_between"][i];
  }
  return samples;
}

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
