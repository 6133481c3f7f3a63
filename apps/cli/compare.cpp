#include <iostream>
#include <memory>

#include "cli/commands.hpp"
#include "cli/flag_checks.hpp"
#include "cli/scenario_options.hpp"
#include "io/controller_yaml.hpp"
#include "io/csv.hpp"
#include "io/scenario_yaml.hpp"
#include "plot/track_figures.hpp"
#include "tool/common.hpp"
#include "tool/compare.hpp"
#include "tool/controller_spec.hpp"
#include "tool/run_record.hpp"

namespace anpc::cli {

using namespace anpc::tool;

namespace {
struct CompareOptions {
  std::vector<std::string> scenarios{"lemniscate", "square"};
  std::optional<std::string> robot;
  std::optional<std::uint64_t> seed;
  std::string out = "out/compare";
  bool plots = true;
};
}  // namespace

std::function<void(const std::vector<std::string>&)> add_compare(CLI::App& app) {
  auto options = std::make_shared<CompareOptions>();
  CLI::App* cmd =
      app.add_subcommand("compare",
                         "Run every controller (anpc with the neural and the nominal predictor, "
                         "kanayama, linear-mpc) on each scenario; writes OUT/compare.csv and "
                         "OUT/compare.md");
  cmd->add_option("--scenario", options->scenarios,
                  "scenario files or built-in names (default: lemniscate square)");
  cmd->add_option("--seed", options->seed, "seed of every random draw (overrides the scenarios)")
      ->check(non_negative_integer());
  add_robot_option(*cmd, options->robot);
  cmd->add_option("--out", options->out, "output folder")->capture_default_str();
  cmd->add_flag("--plots,!--no-plots", options->plots,
                "draw overlaid paths and errors into OUT/figures (gnuplot; default on)");

  return [options](const std::vector<std::string>& args) {
    const CompareOptions& o = *options;
    check_output_dir(o.out);
    const Comparison c = run_compare(
        o.scenarios, o.seed,
        [](const std::string& run) { std::cerr << "compare: " << run << "\n"; },
        [&o](sim::Scenario& s) {
          if (o.robot) use_robot_file(s, *o.robot);
        });
    const std::filesystem::path out(o.out);
    clear_outputs(out, {"compare.csv", "compare.md", "compare.json", "scenario-*.yaml", kFigureSvgs,
                        kFigurePngs});
    io::make_output_dir(out);
    io::write_file_atomically(out / "compare.csv", c.csv);
    io::write_file_atomically(out / "compare.md", c.markdown);
    nlohmann::json record = run_record("compare", args, c.scenarios.front());
    record["runs"] = c.runs;
    write_json(out / "compare.json", record);
    // Each scenario with the controller section the four runs vary the kind and predictor of.
    for (std::size_t i = 0; i < c.scenarios.size(); ++i) {
      write_scenario(out / ("scenario-" + std::to_string(i + 1) + ".yaml"), c.scenarios[i],
                     io::controller_to_json(controller_spec_from(o.scenarios[i])));
    }
    if (o.plots) plot::render_all(c.figures, out / "figures");
    std::cout << c.markdown << "\n";
    const std::size_t run_count = c.rows.size();
    if (c.lost_runs.empty()) {
      std::cout << "every run (" << run_count << ") tracked to its end\n";
    } else {
      std::cout << c.lost_runs.size() << " of " << run_count << " runs lost the robot:\n";
      for (const auto& entry : c.lost_runs) std::cout << "  " << entry << "\n";
    }
    std::cout << "wrote " << out.string() << "/{compare.csv,compare.md,compare.json}\n";
  };
}

}  // namespace anpc::cli
