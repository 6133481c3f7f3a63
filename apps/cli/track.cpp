#include "cli/track.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "anpc/ident/data.hpp"
#include "anpc/ident/identifier.hpp"
#include "anpc/ident/training.hpp"
#include "cli/batch.hpp"
#include "cli/common.hpp"
#include "cli/controller_spec.hpp"
#include "cli/flag_checks.hpp"
#include "cli/metrics_json.hpp"
#include "cli/paper_figures.hpp"
#include "cli/report_builder.hpp"
#include "cli/run_record.hpp"
#include "cli/track_options.hpp"
#include "io/controller_yaml.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/feedforward_json.hpp"
#include "io/model_json.hpp"
#include "io/scenario_yaml.hpp"

namespace anpc::cli {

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

nlohmann::json to_json(const ident::PredictionCheck& c) {
  return {{"steps", c.steps},
          {"rms_position_error_m", c.rms_position_error_m},
          {"rms_displacement_m", c.rms_displacement_m},
          {"relative_error", c.relative_error()},
          {"usable", c.usable()}};
}

std::string poor_identifier_warning(const ident::PredictionCheck& c) {
  char text[512];
  std::snprintf(text, sizeof text,
                "the identifier predicts %d sample%s ahead with a position error of %.3g mm RMS "
                "on validation data, %.2g of the distance the robot covers (above %.2g): too "
                "poor to control with; train it on more or cleaner data, or use --predictor "
                "nominal",
                c.steps, c.steps == 1 ? "" : "s", 1e3 * c.rms_position_error_m, c.relative_error(),
                ident::PredictionCheck::kUsable);
  return text;
}

void warn_poor_identifier(const ident::PredictionCheck& c) {
  std::fprintf(stderr, "warning: %s\n", poor_identifier_warning(c).c_str());
}

TrackResult run_track(const sim::Scenario& scenario, const ControllerSpec& spec,
                      const TrainedModels& given) {
  const auto reference = load_trajectory(scenario);
  TrackResult result;
  static_cast<recipe::Run&>(result) = recipe::run(scenario, *reference, spec, given);
  result.controller_json = io::controller_to_json(result.spec);
  result.controller_json["estimator"] = estimation::to_string(result.spec.anpc.estimator.kind);
  return result;
}

nlohmann::json track_metrics_json(const TrackResult& result, const sim::Scenario& scenario) {
  nlohmann::json metrics = metrics_to_json(result.run.metrics, scenario.transient_s);
  metrics["controller"] = result.controller_json;
  metrics["scenario"] = scenario.name;
  metrics["seed"] = scenario.seed;
  if (result.identifier_check) metrics["identifier_check"] = to_json(*result.identifier_check);
  metrics["warnings"] = result.warnings;
  metrics["max_speed_mps"] = result.spec.motion.max_speed_mps;
  metrics["speed_limit_exceeded"] = speed_limit_exceeded(result.run.metrics, result.spec.motion);
  metrics["adaptation_updates"] = result.adaptation_updates
                                      ? nlohmann::json(*result.adaptation_updates)
                                      : nlohmann::json(nullptr);
  metrics["adaptation_changes_detected"] =
      result.changes_detected ? nlohmann::json(*result.changes_detected) : nlohmann::json(nullptr);
  return metrics;
}

void write_track_folder(const std::filesystem::path& out, const TrackResult& result,
                        const sim::Scenario& s, nlohmann::json record, bool plots, bool report,
                        const std::string& model_file, const std::string& feedforward_file) {
  clear_outputs(out,
                {"trajectory.csv", "metrics.json", "run.json", "scenario.yaml", "identifier.json",
                 "feedforward.json", "report.html", kFigureSvgs, kFigurePngs});
  io::make_output_dir(out);
  io::write_file_atomically(out / "trajectory.csv", trajectory_csv(result.run.samples).str());
  write_json(out / "metrics.json", track_metrics_json(result, s));
  record["controller"] = result.controller_json;
  record["lost"] = loss_to_json(result.run.metrics.lost);
  // The networks it ran with, reusable with --model and --feedforward-model.
  auto source = [](const std::string& file) { return file.empty() ? "trained" : file; };
  if (result.models.identifier && needs_trained_identifier(result.spec)) {
    io::save_model(out / "identifier.json", *result.models.identifier);
    record["identifier"] = source(model_file);
  }
  if (result.models.feedforward && needs_trained_feedforward(result.spec)) {
    io::save_feedforward(out / "feedforward.json", *result.models.feedforward);
    record["feedforward"] = source(feedforward_file);
  }
  write_json(out / "run.json", record);
  write_scenario(out / "scenario.yaml", s, io::controller_to_json(result.spec));
  if (plots) write_track_outputs(out, result.run.samples, record, report && plots, s.engine);
}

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
    {
      // Before the run, which may take a while.
      const auto reference = load_trajectory(s);
      sim::require_sample_count(sim::duration(s, *reference), s.sample_time_s);
      ControllerSpec resolved = spec;
      resolved.apply_scenario(s);
      for (const std::string& w : recipe::start_warnings(s, resolved, *reference)) {
        std::cerr << "warning: " << w << "\n";
      }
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
          recipe::settling_time_at_limits(result.spec.nominal, s.robot.limits, result.spec.motion));
    }
    if (result.identifier_check) {
      const ident::PredictionCheck& c = *result.identifier_check;
      std::printf(
          "  identifier, %d sample%s ahead on validation data: position error %.2f mm RMS, "
          "%.2g of the distance covered\n",
          c.steps, c.steps == 1 ? "" : "s", 1e3 * c.rms_position_error_m, c.relative_error());
      if (!c.usable()) warn_poor_identifier(c);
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
    warn_about_run(m, s.name, &result.spec.motion);
    if (m.lost) {
      throw RunLost("tracking lost: " + sim::describe(*m.lost) + "; the outputs in " +
                    out.string() + " stop there");
    }
  };
}

}  // namespace anpc::cli
