#include <iostream>
#include <memory>
#include <optional>

#include "cli/commands.hpp"
#include "cli/scenario_options.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "tool/common.hpp"
#include "tool/run_record.hpp"
#include "tool/simulate.hpp"

namespace anpc::cli {

using namespace anpc::tool;

namespace {
struct SimulateOptions {
  ScenarioOptions scenario;
  bool prbs = false;
  std::string torques;
};
}  // namespace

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
