#include "tool/track.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "anpc/ident/data.hpp"
#include "anpc/ident/identifier.hpp"
#include "anpc/ident/training.hpp"
#include "io/controller_yaml.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/feedforward_json.hpp"
#include "io/metrics_table.hpp"
#include "io/model_json.hpp"
#include "io/scenario_yaml.hpp"
#include "tool/batch.hpp"
#include "tool/common.hpp"
#include "tool/controller_spec.hpp"
#include "tool/metrics_json.hpp"
#include "tool/paper_figures.hpp"
#include "tool/report_builder.hpp"
#include "tool/run_record.hpp"

namespace anpc::tool {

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
  result.controller_json["estimator"] = estimation::to_string(result.spec.context.estimator.kind);
  return result;
}

nlohmann::json track_metrics_json(const TrackResult& result, const sim::Scenario& scenario) {
  nlohmann::json metrics = io::metrics_to_json(result.run.metrics, scenario.transient_s);
  metrics["controller"] = result.controller_json;
  metrics["scenario"] = scenario.name;
  metrics["seed"] = scenario.seed;
  if (result.identifier_check) metrics["identifier_check"] = to_json(*result.identifier_check);
  metrics["warnings"] = result.warnings;
  metrics["max_speed_mps"] = result.spec.context.motion.max_speed_mps;
  metrics["speed_limit_exceeded"] =
      speed_limit_exceeded(result.run.metrics, result.spec.context.motion);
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

}  // namespace anpc::tool
