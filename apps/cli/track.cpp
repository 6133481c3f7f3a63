#include "cli/track.hpp"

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
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/feedforward_json.hpp"
#include "io/model_json.hpp"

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

nlohmann::json spec_json(const ControllerSpec& spec) {
  const control::MotionLimits& motion = spec.motion();
  const auto limit = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  nlohmann::json j{{"kind", to_string(spec.kind)},
                   {"estimator", estimation::to_string(spec.anpc.estimator.kind)},
                   {"max_speed_mps", limit(motion.max_speed_mps)},
                   {"max_reverse_speed_mps", limit(motion.max_reverse_speed_mps)},
                   {"max_angular_speed_radps", limit(motion.max_angular_speed_radps)}};
  if (spec.kind == ControllerKind::Anpc) {
    const auto& a = spec.anpc;
    j.update({{"predictor", to_string(spec.predictor)},
              {"feedforward", to_string(spec.feedforward)},
              {"adapt", spec.adaptation.enabled},
              {"adapt_feedforward", spec.adapt_feedforward},
              {"adapt_forgetting", spec.adaptation.forgetting},
              {"adapt_initial_covariance", spec.adaptation.initial_covariance},
              {"horizon", a.horizon},
              {"tail_steps", a.tail_steps},
              {"optimizer", control::to_string(a.optimizer)},
              {"apply", a.apply == control::ApplyRule::First ? "first" : "last"},
              {"q", a.q},
              {"q_theta", a.q_theta},
              {"r", a.r},
              {"r_rate", a.r_rate},
              {"q_v", a.q_v},
              {"q_omega", a.q_omega},
              {"motion_limit_weight", a.motion_limit_weight},
              {"max_iterations", a.max_iterations},
              {"tolerance", a.tolerance},
              {"paper_learning_rate", a.paper_learning_rate},
              {"time_budget_us", a.time_budget_us},
              {"warm_start", a.warm_start},
              {"reuse_hessian", a.reuse_hessian}});
  } else if (spec.kind == ControllerKind::Kanayama) {
    const auto& k = spec.kanayama;
    j.update({{"k_x_per_s", k.k_x_per_s},
              {"k_y_per_m2", k.k_y_per_m2},
              {"k_theta_per_m", k.k_theta_per_m},
              {"velocity_loop_gain", k.velocity_loop_gain}});
  } else {
    const auto& m = spec.linear_mpc;
    j.update(
        {{"model", m.model == control::MpcModel::Kinematic ? "kinematic" : "velocity-augmented"},
         {"horizon", m.horizon},
         {"pose_weight", {m.pose_weight.x(), m.pose_weight.y(), m.pose_weight.z()}},
         {"velocity_weight", {m.velocity_weight.x(), m.velocity_weight.y()}},
         {"input_weight", {m.input_weight.x(), m.input_weight.y()}}});
  }
  return j;
}
}  // namespace

nlohmann::json to_json(const ident::PredictionCheck& c) {
  return {{"steps", c.steps},
          {"rms_position_error_m", c.rms_position_error_m},
          {"rms_displacement_m", c.rms_displacement_m},
          {"relative_error", c.relative_error()},
          {"usable", c.usable()}};
}

void warn_poor_identifier(const ident::PredictionCheck& c) {
  std::fprintf(stderr,
               "warning: the identifier predicts %d samples ahead with a position error of %.3g "
               "mm RMS on validation data, %.2g of the distance the robot covers (above %.2g): "
               "too poor to control with; train it on more or cleaner data, or use "
               "--predictor nominal\n",
               c.steps, 1e3 * c.rms_position_error_m, c.relative_error(),
               ident::PredictionCheck::kUsable);
}

ident::IdentifierModel default_identifier(const sim::Scenario& scenario) {
  return train_identifier(scenario, identification_sets(scenario), {});
}

control::FeedforwardModel default_feedforward(const sim::Scenario& scenario,
                                              const ident::IdentifierModel& identifier) {
  return train_feedforward_model(scenario, identifier, {});
}

bool needs_trained_identifier(const ControllerSpec& spec) {
  return spec.kind == ControllerKind::Anpc &&
         (spec.predictor == PredictorKind::Neural || spec.feedforward == FeedforwardKind::Neural);
}

bool needs_trained_feedforward(const ControllerSpec& spec) {
  return spec.kind == ControllerKind::Anpc && spec.feedforward == FeedforwardKind::Neural;
}

TrainedModels train_models(const sim::Scenario& scenario, const ControllerSpec& spec,
                           TrainedModels given) {
  if (needs_trained_feedforward(spec) && given.feedforward &&
      std::abs(given.feedforward->sample_time_s - scenario.sample_time_s) > 1e-12) {
    throw io::InputError("track: the feedforward model was trained at Ts = " +
                         std::to_string(given.feedforward->sample_time_s) +
                         " s, the scenario samples at " + std::to_string(scenario.sample_time_s) +
                         " s");
  }
  // The neural predictor runs through the identifier; a feedforward still to train is trained
  // through it.
  const bool identifier_needed =
      (spec.kind == ControllerKind::Anpc && spec.predictor == PredictorKind::Neural) ||
      (needs_trained_feedforward(spec) && !given.feedforward);
  if (identifier_needed && !given.identifier) given.identifier = default_identifier(scenario);
  if (needs_trained_feedforward(spec) && !given.feedforward) {
    given.feedforward = default_feedforward(scenario, *given.identifier);
  }
  return given;
}

TrackResult run_track(const sim::Scenario& scenario, const ControllerSpec& spec,
                      const std::optional<ident::IdentifierModel>& identifier) {
  return run_track(scenario, spec, TrainedModels{identifier, std::nullopt});
}

TrackResult run_track(const sim::Scenario& scenario, const ControllerSpec& spec_in,
                      const TrainedModels& given) {
  ControllerSpec spec = spec_in;
  spec.apply_scenario(scenario);
  const TrainedModels models = train_models(scenario, spec, given);
  const auto reference = load_trajectory(scenario);
  std::unique_ptr<control::Predictor> neural;
  if (spec.kind == ControllerKind::Anpc && spec.predictor == PredictorKind::Neural) {
    neural = std::make_unique<ident::PostureIdentifier>(*models.identifier, spec.adaptation);
  }
  std::unique_ptr<control::Feedforward> neural_ff;
  if (needs_trained_feedforward(spec)) {
    control::NeuralFeedforwardSettings ff;
    ff.adapt = spec.adapt_feedforward;
    // The feedforward adapts through the predictor's torque Jacobian; build_controller keeps
    // the predictor alive beside it.
    neural_ff = std::make_unique<control::NeuralFeedforward>(*models.feedforward, neural.get(), ff);
  }
  ControllerBundle bundle = build_controller(spec, std::move(neural), std::move(neural_ff));
  const sim::ClosedLoopSettings settings = sim::closed_loop_settings(scenario, *reference);
  TrackResult result;
  if (needs_trained_identifier(spec) && models.identifier) {
    result.identifier_check =
        ident::check_predictions(*models.identifier, validation_set(scenario), spec.anpc.horizon);
  }
  result.run = sim::run_closed_loop(settings, *reference, *bundle.controller);
  result.spec = spec;
  result.controller_json = spec_json(spec);
  result.models = models;
  return result;
}

std::function<void(const std::vector<std::string>&)> add_track(CLI::App& app) {
  auto options = std::make_shared<TrackOptions>();
  CLI::App* cmd = app.add_subcommand(
      "track",
      "Track a reference in closed loop; writes OUT/trajectory.csv, OUT/metrics.json, "
      "OUT/run.json, the figures and OUT/report.html");
  options->scenario.add_to(*cmd, "out/track", true);
  options->controller.add_to(*cmd, true);
  cmd->add_option("--transient", options->transient_s,
                  "metrics after the transient start here [s] (overrides the scenario)")
      ->check(non_negative());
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
    const TrackResult result = run_track(s, spec, given);

    const std::filesystem::path out(o.scenario.out);
    io::make_output_dir(out);
    io::write_file_atomically(out / "trajectory.csv", trajectory_csv(result.run.samples).str());
    nlohmann::json metrics = metrics_to_json(result.run.metrics, s.transient_s);
    metrics["controller"] = result.controller_json;
    metrics["scenario"] = s.name;
    metrics["seed"] = s.seed;
    if (result.identifier_check) metrics["identifier_check"] = to_json(*result.identifier_check);
    write_json(out / "metrics.json", metrics);
    nlohmann::json record = run_record("track", args, s);
    record["controller"] = result.controller_json;
    record["lost"] = loss_to_json(result.run.metrics.lost);
    // The networks it ran with, reusable with --model and --feedforward-model.
    auto source = [](const std::string& file) { return file.empty() ? "trained" : file; };
    if (result.models.identifier && needs_trained_identifier(result.spec)) {
      io::save_model(out / "identifier.json", *result.models.identifier);
      record["identifier"] = source(o.controller.model);
    }
    if (result.models.feedforward && needs_trained_feedforward(result.spec)) {
      io::save_feedforward(out / "feedforward.json", *result.models.feedforward);
      record["feedforward"] = source(o.controller.feedforward_model);
    }
    write_json(out / "run.json", record);
    const bool report = o.plots && o.report;
    if (o.plots) write_track_outputs(out, result.run.samples, record, report);

    const auto& m = result.run.metrics;
    std::cout << "tracked " << s.name << " with " << to_string(spec.kind);
    if (spec.kind == ControllerKind::Anpc) {
      std::cout << " (N = " << spec.anpc.horizon << ", " << to_string(spec.predictor)
                << " predictor, " << control::to_string(spec.anpc.optimizer) << ")";
    }
    std::cout << ", " << m.samples << " samples";
    if (m.lost) std::cout << " (LOST at t = " << fixed_text(m.lost->t_s) << " s)";
    std::cout << "\n";
    if (result.identifier_check) {
      const ident::PredictionCheck& c = *result.identifier_check;
      std::printf(
          "  identifier, %d samples ahead on validation data: position error %.2f mm RMS, "
          "%.2g of the distance covered\n",
          c.steps, 1e3 * c.rms_position_error_m, c.relative_error());
      if (!c.usable()) warn_poor_identifier(c);
    }
    const auto paper =
        spec.kind == ControllerKind::Anpc ? paper_mse(s.name, spec.anpc.horizon) : std::nullopt;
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
    std::cout << "wrote " << out.string() << "/{trajectory.csv,metrics.json,run.json"
              << (result.models.identifier && needs_trained_identifier(result.spec)
                      ? ",identifier.json"
                      : "")
              << (result.models.feedforward && needs_trained_feedforward(result.spec)
                      ? ",feedforward.json"
                      : "")
              << (o.plots ? ",figures/" : "") << (report ? ",report.html" : "") << "}\n";
    warn_about_run(m, s.name);
    if (m.lost) {
      throw RunLost("tracking lost: " + sim::describe(*m.lost) + "; the outputs in " +
                    out.string() + " stop there");
    }
  };
}

}  // namespace anpc::cli
