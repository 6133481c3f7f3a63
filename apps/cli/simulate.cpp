#include "cli/simulate.hpp"

#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "anpc/excitation/prbs.hpp"
#include "anpc/plant/plants.hpp"
#include "cli/common.hpp"
#include "cli/run_record.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"

namespace anpc::cli {

namespace {
struct SimulateOptions {
  ScenarioOptions scenario;
  bool prbs = false;
  std::string torques;
};
}  // namespace

Simulation run_simulation(sim::Scenario s, const std::optional<io::TorqueSchedule>& schedule,
                          bool duration_from_schedule) {
  const auto reference = load_trajectory(s);
  double duration = sim::duration(s, *reference);
  if (schedule && duration_from_schedule) duration = schedule->t_s.back();
  sim::require_sample_count(duration, s.sample_time_s);
  s.duration_s = duration;
  const Pose q0 = sim::initial_pose(s, *reference);
  s.excitation.seed = s.seed;

  const std::unique_ptr<plant::Plant> plant = plant::make_plant(s.robot, s.engine);
  plant::Plant& robot = *plant;
  robot.reset({q0.x(), q0.y(), q0.z(), 0.0, 0.0});
  excitation::Prbs excitation(s.excitation);
  const double ts = s.sample_time_s;
  const auto steps = static_cast<long>(std::llround(duration / ts));
  Simulation out;
  out.rows.reserve(static_cast<std::size_t>(steps) + 1);
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * ts;
    const PlantState state = robot.state();
    const Torques command = schedule ? schedule->at(t) : excitation.value_at(t);
    // The last row shows the torque that would be applied next; it is not integrated.
    const Torques applied =
        k < steps ? robot.step(command, ts) : robot.torque_limits().clamp(command);
    out.rows.push_back({t, state.x_m, state.y_m, state.theta_rad, state.v_mps, state.omega_radps,
                        applied.x(), applied.y()});
  }
  out.scenario = std::move(s);
  return out;
}

std::function<void(const std::vector<std::string>&)> add_simulate(CLI::App& app) {
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* cmd =
      app.add_subcommand("simulate",
                         "Run the robot open loop under a PRBS or a torque file; writes "
                         "OUT/simulation.csv and OUT/run.json");
  options->scenario.add_to(*cmd, "out/simulate", false);
  auto* prbs =
      cmd->add_flag("--prbs", options->prbs, "excite with the scenario's PRBS (seeded by --seed)");
  auto* torques = cmd->add_option("--torques", options->torques,
                                  "CSV file with t,tau_r,tau_l (held until the next row)");
  prbs->excludes(torques);
  torques->excludes(prbs);

  return [options](const std::vector<std::string>& args) {
    const SimulateOptions& o = *options;
    if (!o.prbs && o.torques.empty()) {
      throw io::InputError("simulate: expected --prbs or --torques FILE.csv");
    }
    check_output_dir(o.scenario.out);
    sim::Scenario s = o.scenario.resolve(sim::paper_lemniscate());
    std::optional<io::TorqueSchedule> schedule;
    if (!o.torques.empty()) schedule = io::read_torque_file(o.torques);

    const Simulation run = run_simulation(s, schedule, !o.scenario.duration_s.has_value());
    io::CsvText csv({kSimulationColumns.begin(), kSimulationColumns.end()});
    for (const auto& row : run.rows) csv.row({row.begin(), row.end()});
    s = run.scenario;
    const double duration = *s.duration_s;
    const auto steps = static_cast<long>(run.rows.size()) - 1;

    const std::filesystem::path out(o.scenario.out);
    io::make_output_dir(out);
    io::write_file_atomically(out / "simulation.csv", csv.str());
    nlohmann::json record = run_record("simulate", args, s);
    record["excitation"] = schedule ? nlohmann::json{{"kind", "torque_file"}, {"file", o.torques}}
                                    : nlohmann::json{{"kind", "prbs"}, {"seed", s.seed}};
    write_json(out / "run.json", record);
    write_scenario(out / "scenario.yaml", s);
    std::cout << "wrote " << (out / "simulation.csv").string() << " (" << steps + 1 << " samples, "
              << duration << " s) and " << (out / "run.json").string() << "\n";
  };
}

}  // namespace anpc::cli
