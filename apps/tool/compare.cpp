#include "tool/compare.hpp"

#include <iomanip>
#include <iostream>
#include <sstream>

#include "io/controller_yaml.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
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

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::setprecision(digits) << v;
  return s.str();
}

}  // namespace

const std::vector<std::string>& compare_columns() {
  static const std::vector<std::string> c = [] {
    std::vector<std::string> names{"scenario", "controller"};
    for (const auto& name : error_columns()) names.push_back(name);
    for (const char* name : {"control_effort", "torque_total_variation",
                             "velocity_reversals_whole_run", "velocity_reversals_after_transient",
                             "peak_speed_mps", "step_us_median", "tracking_lost_at_s"}) {
      names.emplace_back(name);
    }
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
  md = "| scenario | controller | MSE x [m²] | MSE y [m²] | MSE θ [rad²] | RMS after transient "
       "x, y [m], θ [rad] | max after transient x, y [m], θ [rad] | max between samples [m] | "
       "effort Σ τ² [N² m²] | torque TV [N m] | reversals, whole run (after transient) | "
       "peak speed [m/s] | tracking |\n"
       "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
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
      CompareRow row{s.name, e.label, error_values(m)};
      row.values.insert(row.values.end(),
                        {m.control_effort, m.torque_total_variation,
                         static_cast<double>(m.velocity_reversals_whole_run),
                         static_cast<double>(m.velocity_reversals_after_transient),
                         m.peak_speed_mps, m.compute_us_median, m.lost ? m.lost->t_s : kNaN});
      csv.row({row.scenario, row.controller}, row.values);
      c.rows.push_back(std::move(row));
      if (m.lost) c.lost_runs.push_back(s.name + " / " + e.label + ": " + sim::describe(*m.lost));
      warn_about_run(m, s.name + " / " + e.label);
      md += "| " + s.name + " | " + e.label + " | " + fixed(m.mse.x(), 3) + " | " +
            fixed(m.mse.y(), 3) + " | " + fixed(m.mse.z(), 3) + " | " +
            fixed(m.rms_after_transient.x(), 2) + ", " + fixed(m.rms_after_transient.y(), 2) +
            ", " + fixed(m.rms_after_transient.z(), 2) + " | " +
            fixed(m.max_abs_error_after_transient.x(), 2) + ", " +
            fixed(m.max_abs_error_after_transient.y(), 2) + ", " +
            fixed(m.max_abs_error_after_transient.z(), 2) + " | " +
            fixed(m.max_position_error_between_samples_m, 2) + " | " + fixed(m.control_effort, 3) +
            " | " + fixed(m.torque_total_variation, 3) + " | " +
            std::to_string(m.velocity_reversals_whole_run) + " (" +
            std::to_string(m.velocity_reversals_after_transient) + ") | " +
            fixed(m.peak_speed_mps, 3) + " | " +
            (m.lost ? "**lost at " + fixed(m.lost->t_s, 4) + " s**" : std::string("ok")) + " |\n";
      nlohmann::json run = metrics_to_json(m, s.transient_s);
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
