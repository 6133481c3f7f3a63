#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/flag_checks.hpp"
#include "cli/scenario_options.hpp"
#include "cli/track_options.hpp"
#include "io/feedforward_json.hpp"
#include "io/model_json.hpp"
#include "io/scenario_yaml.hpp"
#include "tool/common.hpp"
#include "tool/controller_spec.hpp"
#include "tool/paper_figures.hpp"
#include "tool/run_record.hpp"
#include "tool/track.hpp"

namespace anpc::cli {

using namespace anpc::tool;

namespace {
struct TrackOptions {
  ScenarioOptions scenario;
  ControllerOptions controller;
  std::optional<double> transient_s;
  bool plots = true;
  bool report = true;
};

std::string fixed_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

std::function<void(const std::vector<std::string>&)> add_track(CLI::App& app) {
  auto options = std::make_shared<TrackOptions>();
  CLI::App* cmd = app.add_subcommand(
      "track",
      "Track a reference in closed loop; writes OUT/trajectory.csv, OUT/metrics.json, "
      "OUT/run.json, the figures and OUT/report.html");
  options->scenario.add_to(*cmd, "out/track", true);
  options->controller.add_to(*cmd, {}, true);
  cmd->add_option("--transient", options->transient_s,
                  "metrics after the transient start here [s] (overrides the scenario)")
      ->check(number_in(io::kTransientRange.min, io::kTransientRange.max));
  cmd->add_flag("--plots,!--no-plots", options->plots,
                "draw the figures into OUT/figures (gnuplot; default on); --no-plots also skips "
                "the report, which embeds them");
  cmd->add_flag("--report,!--no-report", options->report,
                "write OUT/report.html, one self-contained page with the results, the figures and "
                "an animation of the run (default on)");

  return [options](const std::vector<std::string>& args) {
    const TrackOptions& o = *options;
    check_output_dir(o.scenario.out);
    sim::Scenario s = o.scenario.resolve(sim::paper_lemniscate());
    if (o.transient_s) s.transient_s = *o.transient_s;
    ControllerSpec spec = controller_spec_from(o.scenario.scenario);
    o.controller.apply_to(spec);
    TrainedModels given;
    if (!o.controller.model.empty()) given.identifier = io::load_model(o.controller.model);
    if (!o.controller.feedforward_model.empty()) {
      given.feedforward = io::load_feedforward(o.controller.feedforward_model);
    }
    std::vector<std::string> start_warnings;
    {
      // Before the run, which may take a while.
      const auto reference = load_trajectory(s);
      sim::require_sample_count(sim::duration(s, *reference), s.sample_time_s);
      ControllerSpec resolved = spec;
      resolved.apply_scenario(s);
      start_warnings = recipe::start_warnings(s, resolved, *reference);
      for (const std::string& w : start_warnings) std::cerr << "warning: " << w << "\n";
    }
    const TrackResult result = run_track(s, spec, given);

    const std::filesystem::path out(o.scenario.out);
    const bool report = o.plots && o.report;
    write_track_folder(out, result, s, run_record("track", args, s), o.plots, report,
                       o.controller.model, o.controller.feedforward_model);

    const auto& m = result.run.metrics;
    std::cout << "tracked " << s.name << " with " << to_string(spec.kind);
    if (spec.kind == ControllerKind::Anpc) {
      std::cout << " (N = " << result.spec.anpc.horizon << ", " << to_string(spec.predictor)
                << " predictor, " << control::to_string(spec.anpc.optimizer) << ")";
    }
    std::cout << ", " << m.samples << " samples";
    if (m.lost) std::cout << " (LOST at t = " << fixed_text(m.lost->t_s) << " s)";
    std::cout << "\n";
    ControllerSpec unlengthened = spec;
    unlengthened.horizon_to_limits = false;
    unlengthened.apply_scenario(s);
    if (spec.kind == ControllerKind::Anpc && result.spec.anpc.horizon > unlengthened.anpc.horizon) {
      std::printf(
          "  horizon lengthened from %d to %d steps: the robot needs %.2g s at its torque "
          "limits to turn by 45 degrees (--horizon-to-limits false keeps N)\n",
          unlengthened.anpc.horizon, result.spec.anpc.horizon,
          recipe::settling_time_at_limits(result.spec.context.nominal, s.robot.limits,
                                          result.spec.context.motion));
    }
    if (result.identifier_check) {
      const ident::PredictionCheck& c = *result.identifier_check;
      std::printf(
          "  identifier, %d sample%s ahead on validation data: position error %.2f mm RMS, "
          "%.2g of the distance covered\n",
          c.steps, c.steps == 1 ? "" : "s", 1e3 * c.rms_position_error_m, c.relative_error());
      if (!c.usable()) warn_poor_identifier(c);
    }
    // What the run itself found to warn of (recipe::lift_adaptation_holds).
    for (const std::string& w : result.warnings) {
      if (std::find(start_warnings.begin(), start_warnings.end(), w) == start_warnings.end()) {
        std::cerr << "warning: " << w << "\n";
      }
    }
    if (result.adaptation_updates) {
      const ident::AdaptationSettings& a = result.spec.adaptation;
      std::printf(
          "  online adaptation: the identifier's weights updated on %ld of %d samples (dead zone "
          "%.1f mm)\n",
          *result.adaptation_updates, m.samples, 1e3 * a.effective_dead_zone_m());
    }
    const auto paper = spec.kind == ControllerKind::Anpc
                           ? paper_mse(s.name, result.spec.anpc.horizon)
                           : std::nullopt;
    auto row = [](const char* label, const Pose& p) {
      std::printf("  %-34s %10.5f %10.5f %10.5f\n", label, p.x(), p.y(), p.z());
    };
    std::printf("  %-34s %10s %10s %10s\n", "", "x", "y", "theta");
    row("MSE, all samples (m^2, rad^2)", m.mse);
    if (paper && !m.lost) {
      row("paper's MSE", *paper);
      row("ratio (ours / paper)", m.mse.cwiseQuotient(*paper));
    } else if (m.lost) {
      std::printf(
          "  (the MSE covers the samples up to the loss: not comparable with the paper's)\n");
    }
    const std::string after = "RMS after " + fixed_text(s.transient_s) + " s (m, rad)";
    row(after.c_str(), m.rms_after_transient);
    row("max |error| after transient", m.max_abs_error_after_transient);
    std::printf("  %s\n", motion_summary(m, s.transient_s).c_str());
    std::printf("  control effort %.4g N^2 m^2, step median %.1f us", m.control_effort,
                m.compute_us_median);
    if (m.motion_limited_samples > 0) {
      std::printf(", speed limits held %d of %d samples", m.motion_limited_samples, m.samples);
    }
    std::printf("\n");
    std::cout << "wrote " << out.string() << "/{trajectory.csv,metrics.json,run.json,scenario.yaml"
              << (result.models.identifier && needs_trained_identifier(result.spec)
                      ? ",identifier.json"
                      : "")
              << (result.models.feedforward && needs_trained_feedforward(result.spec)
                      ? ",feedforward.json"
                      : "")
              << (o.plots ? ",figures/" : "") << (report ? ",report.html" : "") << "}\n";
    warn_about_run(m, s.name, &result.spec.context.motion);
    if (m.lost) {
      throw RunLost("tracking lost: " + sim::describe(*m.lost) + "; the outputs in " +
                    out.string() + " stop there");
    }
  };
}

}  // namespace anpc::cli
