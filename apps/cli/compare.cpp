#include "cli/compare.hpp"

#include <iomanip>
#include <iostream>
#include <sstream>

#include "cli/controller_spec.hpp"
#include "cli/metrics_json.hpp"
#include "cli/run_record.hpp"
#include "cli/track.hpp"
#include "io/csv.hpp"
#include "io/scenario_yaml.hpp"

namespace anpc::cli {

namespace {

struct CompareOptions {
  std::vector<std::string> scenarios{"lemniscate", "square"};
  std::optional<std::uint64_t> seed;
  std::string out = "out/compare";
};

struct Entry {
  std::string label;
  ControllerSpec spec;
};

std::vector<Entry> controllers(const std::string& scenario) {
  ControllerSpec base = controller_spec_from(scenario);
  std::vector<Entry> out;
  Entry anpc{"anpc (neural)", base};
  anpc.spec.kind = ControllerKind::Anpc;
  anpc.spec.predictor = PredictorKind::Neural;
  out.push_back(anpc);
  Entry nominal{"anpc (nominal model)", base};
  nominal.spec.kind = ControllerKind::Anpc;
  nominal.spec.predictor = PredictorKind::Nominal;
  out.push_back(nominal);
  Entry kanayama{"kanayama", base};
  kanayama.spec.kind = ControllerKind::Kanayama;
  out.push_back(kanayama);
  Entry mpc{"linear-mpc", base};
  mpc.spec.kind = ControllerKind::LinearMpc;
  out.push_back(mpc);
  return out;
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::setprecision(digits) << v;
  return s.str();
}

}  // namespace

std::function<void(const std::vector<std::string>&)> add_compare(CLI::App& app) {
  auto options = std::make_shared<CompareOptions>();
  CLI::App* cmd = app.add_subcommand(
      "compare", "Run every controller (anpc with the neural and the nominal predictor, "
                 "kanayama, linear-mpc) on each scenario; writes OUT/compare.csv and "
                 "OUT/compare.md");
  cmd->add_option("--scenario", options->scenarios,
                  "scenario files or built-in names (default: lemniscate square)");
  cmd->add_option("--seed", options->seed, "seed of every random draw (overrides the scenarios)");
  cmd->add_option("--out", options->out, "output folder")->capture_default_str();

  return [options](const std::vector<std::string>& args) {
    const CompareOptions& o = *options;
    io::CsvText csv({"scenario", "controller", "mse_x", "mse_y", "mse_theta", "rms_after_x",
                     "rms_after_y", "rms_after_theta", "max_after_x", "max_after_y",
                     "max_after_theta", "max_between_samples_m", "control_effort",
                     "torque_total_variation", "velocity_reversals", "step_us_median"});
    std::string md =
        "| scenario | controller | MSE x [m²] | MSE y [m²] | MSE θ [rad²] | RMS after transient "
        "x, y [m], θ [rad] | max after transient x, y [m], θ [rad] | max between samples [m] | "
        "effort Σ τ² [N² m²] | torque TV [N m] | reversals |\n"
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
    nlohmann::json runs = nlohmann::json::array();
    std::vector<sim::Scenario> resolved;
    for (const auto& name : o.scenarios) {
      sim::Scenario s = io::scenario_by_name_or_file(name);
      if (o.seed) s.seed = *o.seed;
      resolved.push_back(s);
    }
    for (std::size_t i = 0; i < resolved.size(); ++i) {
      const sim::Scenario& s = resolved[i];
      // One identifier per scenario, shared by the neural runs.
      const ident::IdentifierModel model = default_identifier(s);
      for (const Entry& e : controllers(o.scenarios[i])) {
        std::cerr << "compare: " << s.name << " / " << e.label << "\n";
        const TrackResult r = run_track(s, e.spec, model);
        const sim::Metrics& m = r.run.metrics;
        csv.row({static_cast<double>(i), 0.0, m.mse.x(), m.mse.y(), m.mse.z(),
                 m.rms_after_transient.x(), m.rms_after_transient.y(), m.rms_after_transient.z(),
                 m.max_abs_error_after_transient.x(), m.max_abs_error_after_transient.y(),
                 m.max_abs_error_after_transient.z(), m.max_position_error_between_samples_m,
                 m.control_effort, m.torque_total_variation,
                 static_cast<double>(m.velocity_reversals), m.compute_us_median});
        md += "| " + s.name + " | " + e.label + " | " + fixed(m.mse.x(), 3) + " | " +
              fixed(m.mse.y(), 3) + " | " + fixed(m.mse.z(), 3) + " | " +
              fixed(m.rms_after_transient.x(), 2) + ", " + fixed(m.rms_after_transient.y(), 2) +
              ", " + fixed(m.rms_after_transient.z(), 2) + " | " +
              fixed(m.max_abs_error_after_transient.x(), 2) + ", " +
              fixed(m.max_abs_error_after_transient.y(), 2) + ", " +
              fixed(m.max_abs_error_after_transient.z(), 2) + " | " +
              fixed(m.max_position_error_between_samples_m, 2) + " | " +
              fixed(m.control_effort, 3) + " | " + fixed(m.torque_total_variation, 3) + " | " +
              std::to_string(m.velocity_reversals) + " |\n";
        nlohmann::json run = metrics_to_json(m, s.transient_s);
        run["scenario"] = s.name;
        run["controller"] = r.controller_json;
        run["label"] = e.label;
        runs.push_back(run);
      }
    }
    // The CSV names scenarios and controllers in text; CsvText holds numbers, so patch them in.
    std::string text = csv.str();
    std::string named;
    std::istringstream lines(text);
    std::string line;
    std::getline(lines, line);
    named += line + "\n";
    std::size_t row = 0;
    while (std::getline(lines, line)) {
      const auto& run = runs[row++];
      const std::size_t second = line.find(',', line.find(',') + 1);
      named += run["scenario"].get<std::string>() + "," + run["label"].get<std::string>() +
               line.substr(second) + "\n";
    }
    const std::filesystem::path out(o.out);
    io::make_output_dir(out);
    io::write_file_atomically(out / "compare.csv", named);
    io::write_file_atomically(out / "compare.md", md);
    nlohmann::json record = run_record("compare", args, resolved.front());
    record["runs"] = runs;
    write_json(out / "compare.json", record);
    std::cout << md << "\nwrote " << out.string() << "/{compare.csv,compare.md,compare.json}\n";
  };
}

}  // namespace anpc::cli
