#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/flag_checks.hpp"
#include "cli/scenario_options.hpp"
#include "io/csv.hpp"
#include "io/model_json.hpp"
#include "io/scenario_yaml.hpp"
#include "tool/common.hpp"
#include "tool/identify.hpp"
#include "tool/progress.hpp"
#include "tool/run_record.hpp"
#include "tool/track.hpp"

namespace anpc::cli {

using namespace anpc::tool;

namespace {
struct IdentifyOptions {
  std::string scenario;
  std::optional<std::string> robot;
  IdentifySettings settings;
  std::optional<std::uint64_t> seed;
  std::string log;
  std::string out = "out/identify";
};

// "2 torques back (from the data), " for the increment form; nothing for the paper's.
std::string torque_history_text(const ident::TrainingResult& result) {
  if (result.model.form != ident::ModelForm::Increment) return "";
  const int h = result.model.torque_history;
  return std::to_string(h) + (h == 1 ? " torque" : " torques") + " back" +
         (result.torque_history_choice ? " (from the data)" : "") + ", ";
}
}  // namespace

std::function<void(const std::vector<std::string>&)> add_identify(CLI::App& app) {
  auto options = std::make_shared<IdentifyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "identify",
      "Learn the posture identifier from PRBS excitation data; writes OUT/model.json, "
      "OUT/identification.csv, OUT/metrics.json and OUT/run.json");
  IdentifyOptions& o = *options;
  IdentifySettings& i = o.settings;
  cmd->add_option("--scenario", o.scenario,
                  "scenario YAML file or built-in (lemniscate, square): the robot, Ts, seed, "
                  "sensor; its disturbance is not used unless --disturbance says so");
  add_robot_option(*cmd, o.robot);
  cmd->add_option("--form", i.form, "model form: increment (default) or paper")
      ->check(CLI::IsMember({"paper", "increment"}));
  cmd->add_option("--coordinates", i.coordinates,
                  "increment form: arc (default) or robot_frame (docs/identification.md)")
      ->check(CLI::IsMember({"arc", "robot_frame"}));
  cmd->add_option("--torque-history", i.torque_history,
                  "increment form: the previous torques in the identifier's input, 1-" +
                      std::to_string(ident::kMaxTorqueHistory) +
                      ", or 0 (default) to choose from the data (2 for a motor lag; "
                      "docs/identification.md)")
      ->check(integer_in(0, ident::kMaxTorqueHistory))
      ->capture_default_str();
  cmd->add_option("--optimizer", i.optimizer,
                  "lm (Levenberg-Marquardt, default), adam, or gd (the paper's gradient descent "
                  "at 0.1 and its schedule)")
      ->check(CLI::IsMember({"lm", "adam", "gd"}));
  cmd->add_option("--samples", i.samples, "training samples (the paper: 125)")
      ->check(integer_in(kMinIdentifySamples, kMaxIdentifySamples))
      ->capture_default_str();
  cmd->add_option("--validation-samples", i.validation_samples, "validation samples")
      ->check(integer_in(kMinIdentifySamples, kMaxIdentifySamples))
      ->capture_default_str();
  cmd->add_option("--seed", o.seed,
                  "seed of the training data and the weights (overrides the "
                  "scenario); the validation set uses another seed")
      ->check(non_negative_integer());
  cmd->add_option("--disturbance", i.disturbance, "none (default) or paper")
      ->check(CLI::IsMember({"none", "paper"}));
  cmd->add_option("--log", o.log,
                  "learn from a log of the robot instead (CSV: t,tau_r,tau_l,x,y,theta, optional "
                  "wheel_speed_r,wheel_speed_l; a trajectory.csv of track reads as one; "
                  "docs/identification.md)");
  cmd->add_option("--out", o.out, "output folder")->capture_default_str();

  return [options](const std::vector<std::string>& args) {
    const IdentifyOptions& opt = *options;
    check_output_dir(opt.out);
    sim::Scenario scenario =
        opt.scenario.empty() ? sim::paper_lemniscate() : io::scenario_by_name_or_file(opt.scenario);
    if (opt.robot) use_robot_file(scenario, *opt.robot);
    if (opt.seed) scenario.seed = *opt.seed;
    std::optional<io::PoseLog> log;
    if (!opt.log.empty()) log = io::read_log_file(opt.log);

    ProgressBar bar(std::cerr, stderr_is_tty());
    const auto on_progress = [&bar](const ident::TrainingProgress& p) {
      std::ostringstream detail;
      detail.precision(3);
      detail << "loss " << std::scientific << p.training_loss << "  validation "
             << p.validation_loss;
      bar.update(p.phase == ident::TrainingPhase::SeriesParallel ? "series-parallel" : "parallel",
                 p.epoch, p.epochs, detail.str());
    };
    const Identification r =
        log ? run_identify_log(scenario, opt.settings, *log, opt.log, on_progress)
            : run_identify(scenario, opt.settings, on_progress);
    bar.finish();
    const sim::Scenario& s = r.scenario;
    const ident::IdentificationMetrics& m = r.metrics;
    const IdentifySettings& set = opt.settings;

    nlohmann::json record = run_record("identify", args, s);
    record["identification"] = {
        {"form", set.form},
        {"optimizer", set.optimizer},
        {"samples", log ? r.training.samples() : set.samples},
        {"validation_samples", log ? r.validation.samples() : set.validation_samples},
        {"disturbance", set.disturbance.value_or("none")},
        {"torque_history", set.torque_history}};
    if (log) record["identification"]["log"] = opt.log;

    const std::filesystem::path out(opt.out);
    io::make_output_dir(out);
    io::save_model(out / "model.json", r.result.model);
    io::write_file_atomically(out / "identification.csv", identification_csv(r));
    write_json(out / "metrics.json", identify_metrics_json(r, set));
    write_json(out / "run.json", record);
    write_scenario(out / "scenario.yaml", s);
    std::cout << "wrote " << (out / "model.json").string() << ", identification.csv, "
              << "metrics.json, run.json and scenario.yaml (" << set.form << " form, "
              << torque_history_text(r.result) << r.training.samples() << " samples, "
              << r.result.seconds << " s)\n"
              << "parallel MSE over " << ident::kPaperWindow << " samples: training ("
              << m.train_mse_parallel.transpose() << "), validation ("
              << m.validation_mse_parallel.transpose() << "); jacobian error ("
              << m.jacobian_error.transpose() << ")\n";
    std::printf(
        "%d sample%s ahead on validation data: position error %.2f mm RMS, %.2g of the "
        "distance covered\n",
        r.check.steps, r.check.steps == 1 ? "" : "s", 1e3 * r.check.rms_position_error_m,
        r.check.relative_error());
    if (!r.check.usable()) warn_poor_identifier(r.check);
  };
}

}  // namespace anpc::cli
