#include "tool/compare.hpp"

#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "anpc/sim/metric_table.hpp"
#include "io/controller_yaml.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/metrics_table.hpp"
#include "io/scenario_yaml.hpp"
#include "plot/track_figures.hpp"
#include "tool/common.hpp"
#include "tool/controller_spec.hpp"
#include "tool/metrics_json.hpp"
#include "tool/run_record.hpp"
#include "tool/track.hpp"

namespace anpc::tool {

namespace {

// Overlaid paths (with the reference) and position errors of every controller on one scenario.
std::vector<plot::Figure> overlay_figures(const std::string& scenario,
                                          const std::vector<std::string>& labels,
                                          const std::vector<sim::RunResult>& runs) {
  plot::Figure path{
      scenario + "_path", scenario + ": paths of every controller", "x [m]", "y [m]", {}, true};
  plot::Figure error{scenario + "_position_error",
                     scenario + ": position error |p_r - p|",
                     "t [s]",
                     "error [m]",
                     {}};
  plot::Figure heading{
      scenario + "_orientation_error", scenario + ": orientation error", "t [s]", "e_θ [rad]", {}};
  plot::Series reference{"reference", {}, {}, "lines", "2"};
  for (const auto& r : runs.front().samples) {
    reference.x.push_back(r.reference.x());
    reference.y.push_back(r.reference.y());
  }
  path.series.push_back(reference);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    plot::Series p{labels[i], {}, {}, "lines", ""}, e{labels[i], {}, {}, "lines", ""},
        h{labels[i], {}, {}, "lines", ""};
    for (const auto& r : runs[i].samples) {
      p.x.push_back(r.state.x_m);
      p.y.push_back(r.state.y_m);
      e.x.push_back(r.t_s);
      e.y.push_back(r.error.head<2>().norm());
      h.x.push_back(r.t_s);
      h.y.push_back(r.error.z());
    }
    path.series.push_back(p);
    error.series.push_back(e);
    heading.series.push_back(h);
  }
  return {path, error, heading};
}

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

// The figures compare.md shows, in its order (compare.csv has them all).
const std::vector<const sim::MetricColumn*>& markdown_columns() {
  static const std::vector<const sim::MetricColumn*> c = sim::metrics_named(
      {"mse_x", "mse_y", "mse_theta", "rms_after_x", "rms_after_y", "rms_after_theta",
       "max_after_position_m", "max_between_samples_m", "control_effort", "torque_total_variation",
       "velocity_reversals_whole_run", "velocity_reversals_after_transient", "peak_speed_mps"});
  return c;
}

// A heading's unit, " [m²]" for m^2; none for a count or a code.
std::string unit_text(std::string_view unit) {
  if (unit.empty() || unit == "1") return "";
  std::string s = " [";
  for (std::size_t i = 0; i < unit.size(); ++i) {
    if (unit[i] == '^' && i + 1 < unit.size() && unit[i + 1] == '2') {
      s += "²";
      ++i;
    } else {
      s += unit[i];
    }
  }
  return s + "]";
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::setprecision(digits) << v;
  return s.str();
}

}  // namespace

const std::vector<std::string>& compare_columns() {
  static const std::vector<std::string> c = [] {
    std::vector<std::string> names{"scenario", "controller"};
    for (const auto& name : io::metric_names()) names.push_back(name);
    return names;
  }();
  return c;
}

Comparison run_compare(const std::vector<std::string>& scenarios,
                       const std::optional<std::uint64_t>& seed,
                       const std::function<void(const std::string&)>& progress,
                       const std::function<void(sim::Scenario&)>& adjust) {
  if (scenarios.empty()) throw io::InputError("compare: expected at least one scenario");
  Comparison c;
  io::CsvText csv(compare_columns());
  std::string& md = c.markdown;
  std::vector<std::string> header{"scenario", "controller"};
  for (const sim::MetricColumn* col : markdown_columns()) {
    header.push_back(std::string(col->name) + unit_text(col->unit));
  }
  header.emplace_back("tracking");
  md = "|";
  for (const auto& h : header) md += " " + h + " |";
  md += "\n|";
  for (std::size_t k = 0; k < header.size(); ++k) md += " --- |";
  md += "\n";
  c.runs = nlohmann::json::array();
  for (const auto& name : scenarios) {
    sim::Scenario s = io::scenario_by_name_or_file(name);
    if (adjust) adjust(s);
    if (seed) s.seed = *seed;
    c.scenarios.push_back(s);
  }
  for (std::size_t i = 0; i < c.scenarios.size(); ++i) {
    const sim::Scenario& s = c.scenarios[i];
    // One identifier and one feedforward per scenario, shared by the anpc runs.
    TrainedModels models;
    for (const Entry& e : controllers(scenarios[i])) {
      ControllerSpec spec = e.spec;
      spec.apply_scenario(s);
      models = recipe::train_models(s, spec, std::move(models));
    }
    std::vector<std::string> labels;
    std::vector<sim::RunResult> scenario_runs;
    for (const Entry& e : controllers(scenarios[i])) {
      if (progress) progress(s.name + " / " + e.label);
      const TrackResult r = run_track(s, e.spec, models);
      const sim::Metrics& m = r.run.metrics;
      CompareRow row{s.name, e.label, io::metric_values(m)};
      csv.row({row.scenario, row.controller}, row.values);
      c.rows.push_back(std::move(row));
      if (m.lost) c.lost_runs.push_back(s.name + " / " + e.label + ": " + sim::describe(*m.lost));
      warn_about_run(m, s.name + " / " + e.label);
      md += "| " + s.name + " | " + e.label + " |";
      for (const sim::MetricColumn* col : markdown_columns()) {
        const double v = col->get(m);
        md += " " +
              (col->kind == sim::MetricKind::Count ? std::to_string(std::lround(v)) : fixed(v, 3)) +
              " |";
      }
      md += (m.lost ? " **lost at " + fixed(m.lost->t_s, 4) + " s**" : std::string(" ok")) + " |\n";
      nlohmann::json run = io::metrics_to_json(m, s.transient_s);
      run["scenario"] = s.name;
      run["controller"] = r.controller_json;
      run["label"] = e.label;
      c.runs.push_back(run);
      labels.push_back(e.label);
      scenario_runs.push_back(r.run);
    }
    for (auto& f : overlay_figures(s.name, labels, scenario_runs)) c.figures.push_back(f);
  }
  c.csv = csv.str();
  return c;
}

}  // namespace anpc::tool
