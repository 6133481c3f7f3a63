#include "tool/identify.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <utility>

#include "anpc/ident/data.hpp"
#include "anpc/ident/metrics.hpp"
#include "anpc/ident/training.hpp"
#include "anpc/recipe/run.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/model_json.hpp"
#include "io/scenario_yaml.hpp"
#include "tool/common.hpp"
#include "tool/progress.hpp"
#include "tool/run_record.hpp"
#include "tool/track.hpp"

namespace anpc::tool {

namespace {

nlohmann::json components(const Eigen::Vector3d& v) {
  return {{"x", v.x()}, {"y", v.y()}, {"theta", v.z()}};
}

void append_number(std::string& s, double v) {
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  s.append(buffer, r.ptr);
}

void append_rows(std::string& csv, const char* set, const ident::IdentificationData& d,
                 const ident::Predictions& p) {
  for (int k = 0; k < d.samples(); ++k) {
    csv += set;
    for (double v : identification_row(d, p, k)) {
      csv += ',';
      append_number(csv, v);
    }
    csv += '\n';
  }
}

ident::TrainingSettings training_settings(const IdentifySettings& o, std::uint64_t seed) {
  const auto form = ident::model_form_from_string(o.form);
  if (!form)
    throw io::input_error("--form", "", "expected paper or increment, got '" + o.form + "'");
  ident::TrainingSettings s;
  if (o.optimizer == "gd") {
    s = ident::TrainingSettings::paper();
  } else if (o.optimizer == "adam") {
    s = ident::TrainingSettings::adam();
  } else if (o.optimizer != "lm") {
    throw io::input_error("--optimizer", "", "expected lm, adam or gd, got '" + o.optimizer + "'");
  }
  s.form = *form;
  const auto coordinates = ident::increment_coordinates_from_string(o.coordinates);
  if (!coordinates) {
    throw io::input_error("--coordinates", "",
                          "expected arc or robot_frame, got '" + o.coordinates + "'");
  }
  s.coordinates = *coordinates;
  // The paper's form is the paper's network (no direct connection); the increment form uses D.
  s.direct_input_output = *form == ident::ModelForm::Increment;
  s.least_squares_initialisation = o.optimizer != "gd";
  if (o.torque_history < 0 || o.torque_history > ident::kMaxTorqueHistory) {
    throw io::input_error("--torque-history", "",
                          "expected an integer in [0, " + std::to_string(ident::kMaxTorqueHistory) +
                              "], got " + std::to_string(o.torque_history));
  }
  s.torque_history = o.torque_history;
  s.seed = seed;
  return s;
}

}  // namespace

std::array<double, 14> identification_row(const ident::IdentificationData& d,
                                          const ident::Predictions& p, int k) {
  const auto i = static_cast<std::size_t>(k);
  return {d.time_s[i + 1],          d.excitation[i].x(),      d.excitation[i].y(),
          d.torque[i].x(),          d.torque[i].y(),          d.measured[i + 1].x(),
          d.measured[i + 1].y(),    d.measured[i + 1].z(),    p.series_parallel[i].x(),
          p.series_parallel[i].y(), p.series_parallel[i].z(), p.parallel[i].x(),
          p.parallel[i].y(),        p.parallel[i].z()};
}

const std::vector<std::string>& identification_columns() {
  static const std::vector<std::string> c{"set",
                                          "t",
                                          "tau_r_excitation",
                                          "tau_l_excitation",
                                          "tau_r",
                                          "tau_l",
                                          "x",
                                          "y",
                                          "theta",
                                          "x_series_parallel",
                                          "y_series_parallel",
                                          "theta_series_parallel",
                                          "x_parallel",
                                          "y_parallel",
                                          "theta_parallel"};
  return c;
}

Identification run_identify(sim::Scenario s, const IdentifySettings& opt,
                            const std::function<void(const ident::TrainingProgress&)>& progress) {
  for (const auto& [name, value] : {std::pair{"--samples", opt.samples},
                                    std::pair{"--validation-samples", opt.validation_samples}}) {
    if (value < kMinIdentifySamples || value > kMaxIdentifySamples) {
      throw io::input_error(name, "",
                            "expected an integer in [" + std::to_string(kMinIdentifySamples) +
                                ", " + std::to_string(kMaxIdentifySamples) + "], got " +
                                std::to_string(value));
    }
  }
  if (opt.disturbance && *opt.disturbance != "none" && *opt.disturbance != "paper") {
    throw io::input_error("--disturbance", "",
                          "expected none or paper, got '" + *opt.disturbance + "'");
  }
  // The paper adds the disturbance only in the control experiments.
  s.robot.disturbance = opt.disturbance && *opt.disturbance == "paper" ? plant::Disturbance::paper()
                                                                       : plant::Disturbance::none();
  ident::DataSettings data = recipe::identification_data_settings(s, opt.samples);
  // Learnt from what the sensor gives, on one time line and smoothed (docs/robustness.md).
  const estimation::EstimatorSettings estimator = sim::estimator_settings(s);
  ident::IdentificationData training =
      ident::condition_for_learning(ident::generate_data(data), s.sensor, estimator);
  data.samples = opt.validation_samples;
  data.seed = ident::validation_seed(s.seed);
  ident::IdentificationData validation =
      ident::condition_for_learning(ident::generate_data(data), s.sensor, estimator);
  return run_identify_data(std::move(s), opt, std::move(training), std::move(validation), progress);
}

Identification run_identify_data(sim::Scenario s, const IdentifySettings& opt,
                                 ident::IdentificationData training,
                                 ident::IdentificationData validation,
                                 const ident::ProgressCallback& progress) {
  Identification out;
  out.settings = training_settings(opt, s.seed);
  out.scenario = std::move(s);
  out.training = std::move(training);
  out.validation = std::move(validation);
  out.result = ident::train(out.training, out.validation, out.settings, progress);
  out.metrics = ident::evaluate(out.result.model, out.training, out.validation);
  out.check = ident::check_predictions(out.result.model, out.validation);
  return out;
}

namespace {
// Rows [first, last] of a log as a data set: torque k held from row k to row k + 1.
ident::IdentificationData log_rows(const io::PoseLog& log, std::size_t first, std::size_t last,
                                   const sim::Scenario& s) {
  ident::IdentificationData d;
  d.sample_time_s = log.sample_time_s;
  d.robot = s.robot;
  d.engine = s.engine;
  for (std::size_t i = first; i <= last; ++i) {
    d.time_s.push_back(log.t_s[i]);
    d.measured.push_back(log.pose[i]);
    if (!log.wheel_speeds.empty()) d.wheel_speeds.push_back(log.wheel_speeds[i]);
    if (i < last) {
      d.torque.push_back(log.torque[i]);
      d.excitation.push_back(log.torque[i]);
    }
  }
  return d;
}
}  // namespace

Identification run_identify_log(
    sim::Scenario s, const IdentifySettings& opt, const io::PoseLog& log, const std::string& file,
    const std::function<void(const ident::TrainingProgress&)>& progress) {
  const int samples = static_cast<int>(log.t_s.size()) - 1;
  const int validation = static_cast<int>(std::floor(kLogValidationShare * samples));
  const int training = samples - validation;
  if (training < recipe::kFewestIdentificationSamples || validation < kFewestLogValidationSamples) {
    throw io::input_error(
        file, "",
        "expected at least " +
            std::to_string(recipe::kFewestIdentificationSamples + kFewestLogValidationSamples + 1) +
            " rows to train on (" + std::to_string(recipe::kFewestIdentificationSamples) +
            " training samples, then a quarter of the log for validation), got " +
            std::to_string(samples + 1));
  }
  s.sample_time_s = log.sample_time_s;
  s.duration_s = log.t_s.back() - log.t_s.front();
  ident::IdentificationData train_rows = log_rows(log, 0, static_cast<std::size_t>(training), s);
  ident::IdentificationData validation_rows =
      log_rows(log, static_cast<std::size_t>(training), static_cast<std::size_t>(samples), s);
  return run_identify_data(std::move(s), opt, std::move(train_rows), std::move(validation_rows),
                           progress);
}

std::string identification_csv(const Identification& r) {
  std::string csv;
  for (const auto& c : identification_columns()) csv += (csv.empty() ? "" : ",") + c;
  csv += '\n';
  append_rows(csv, "training", r.training, ident::predict(r.result.model, r.training));
  append_rows(csv, "validation", r.validation, ident::predict(r.result.model, r.validation));
  return csv;
}

namespace {
// The increment form's torque history, and when the data chose it, the validation residual of
// the linear model of each history, 1 to kMaxTorqueHistory (torque_history.hpp), per component
// of the increment.
nlohmann::json torque_history_json(const ident::TrainingResult& result) {
  nlohmann::json j = {{"previous_torques", result.model.torque_history},
                      {"chosen_from_data", result.torque_history_choice.has_value()}};
  if (result.torque_history_choice) {
    nlohmann::json rows = nlohmann::json::array();
    for (const Eigen::Vector3d& rms : result.torque_history_choice->residual_rms) {
      rows.push_back({{"forward_m", rms.x()}, {"lateral_m", rms.y()}, {"heading_rad", rms.z()}});
    }
    j["linear_residual_rms"] = rows;
  }
  return j;
}
}  // namespace

nlohmann::json identify_metrics_json(const Identification& r, const IdentifySettings& opt) {
  const ident::IdentificationMetrics& m = r.metrics;
  return {
      {"check", to_json(r.check)},
      {"form", opt.form},
      {"coordinates", std::string(ident::to_string(r.result.model.coordinates))},
      {"torque_history", torque_history_json(r.result)},
      {"optimizer", std::string(ident::to_string(r.settings.optimizer))},
      {"window_samples", ident::kPaperWindow},
      {"train_mse_series_parallel", components(m.train_mse_series_parallel)},
      {"train_mse_parallel", components(m.train_mse_parallel)},
      {"validation_mse_series_parallel", components(m.validation_mse_series_parallel)},
      {"validation_mse_parallel", components(m.validation_mse_parallel)},
      {"validation_mse_5_steps_ahead", components(m.validation_mse_5_steps_ahead)},
      {"jacobian_error", components(m.jacobian_error)},
      {"epochs",
       {{"series_parallel", r.result.series_parallel_epochs},
        {"parallel", r.result.parallel_epochs}}},
      {"training_seconds", r.result.seconds},
      {"training_samples", r.training.samples()},
      {"validation_samples", r.validation.samples()},
      {"seed", r.scenario.seed},
      {"validation_seed", ident::validation_seed(r.scenario.seed)},
      {"warnings", r.check.usable() ? nlohmann::json::array()
                                    : nlohmann::json::array({poor_identifier_warning(r.check)})},
  };
}

}  // namespace anpc::tool
