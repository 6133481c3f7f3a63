#include "anpc/recipe/run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "anpc/control/baselines/kanayama.hpp"
#include "anpc/control/baselines/linear_mpc.hpp"
#include "anpc/control/nominal_predictor.hpp"
#include "anpc/control/predictive_controller.hpp"
#include "anpc/control/real_time_iteration.hpp"
#include "anpc/ident/identifier.hpp"

namespace anpc::recipe {

namespace {
std::string g_text(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}
}  // namespace

ident::DataSettings identification_data_settings(const sim::Scenario& scenario, int samples) {
  ident::DataSettings data;
  data.samples = samples;
  data.sample_time_s = scenario.sample_time_s;
  data.seed = scenario.seed;
  data.robot = scenario.robot;
  data.engine = scenario.engine;
  data.nominal = sim::nominal_model(scenario);
  data.excitation = data.excitation.for_robot(data.nominal, scenario.robot.limits);
  data.sensor = scenario.sensor;
  return data;
}

sim::Scenario at_prediction_step(const sim::Scenario& scenario, const ControllerSpec& spec) {
  ControllerSpec resolved = spec;
  resolved.apply_scenario(scenario);
  const double step_s = resolved.anpc.prediction_step_s;
  sim::Scenario out = scenario;
  if (step_s == scenario.sample_time_s) return out;
  // The sensor's delay is a time: the same time in the step's samples (rounded; the data are
  // conditioned onto one time line anyway).
  out.sensor.delay_samples = static_cast<int>(
      std::lround(scenario.sensor.delay_samples * scenario.sample_time_s / step_s));
  out.sample_time_s = step_s;
  return out;
}

namespace {
ident::IdentificationData identification_set(const sim::Scenario& scenario, bool validation) {
  const double step_s = scenario.sample_time_s;
  const int samples = static_cast<int>(std::lround(kIdentificationDuration_s / step_s));
  if (samples < kFewestIdentificationSamples) {
    throw std::invalid_argument(
        "a prediction step of " + g_text(step_s) + " s leaves " + std::to_string(samples) +
        (samples == 1 ? " sample" : " samples") + " in the " + g_text(kIdentificationDuration_s) +
        " s of identification data; the networks need " +
        std::to_string(kFewestIdentificationSamples) + " (a step of at most " +
        g_text(kIdentificationDuration_s / kFewestIdentificationSamples) +
        " s): lower the sample time or prediction_step_s");
  }
  ident::DataSettings data = identification_data_settings(scenario, samples);
  data.robot.disturbance = plant::Disturbance::none();  // the paper adds it only in control
  data.robot.events.clear();
  if (validation) data.seed = ident::validation_seed(scenario.seed);
  // Learnt from what the sensor gives, on one time line and smoothed (docs/robustness.md).
  return ident::condition_for_learning(ident::generate_data(data), data.sensor,
                                       sim::estimator_settings(scenario));
}
}  // namespace

IdentificationSets identification_sets(const sim::Scenario& scenario) {
  return {identification_set(scenario, false), identification_set(scenario, true)};
}

ident::IdentificationData validation_set(const sim::Scenario& scenario) {
  return identification_set(scenario, true);
}

ident::TrainingSettings identifier_training_settings(std::uint64_t seed) {
  ident::TrainingSettings settings;
  settings.seed = seed;
  return settings;
}

ident::IdentifierModel train_identifier(const sim::Scenario& scenario,
                                        const IdentificationSets& sets,
                                        const ident::ProgressCallback& progress) {
  return ident::train(sets.training, sets.validation, identifier_training_settings(scenario.seed),
                      progress)
      .model;
}

ident::IdentifierModel train_identifier(const sim::Scenario& scenario) {
  return train_identifier(scenario, identification_sets(scenario));
}

control::FeedforwardModel train_feedforward(const sim::Scenario& scenario,
                                            const ident::IdentifierModel& identifier,
                                            const learning::FeedforwardProgressCallback& progress) {
  learning::FeedforwardTrainingSettings settings;
  settings.seed = scenario.seed;
  return learning::train_feedforward(ident::PostureIdentifier(identifier), settings, progress)
      .model;
}

bool needs_trained_identifier(const ControllerSpec& spec) {
  return spec.kind == ControllerKind::Anpc &&
         (spec.predictor == PredictorKind::Neural || spec.feedforward == FeedforwardKind::Neural);
}

bool needs_trained_feedforward(const ControllerSpec& spec) {
  return spec.kind == ControllerKind::Anpc && spec.feedforward == FeedforwardKind::Neural;
}

namespace {
// A model of another step than the controller predicts at is refused, naming both.
void require_step(const char* what, double model_step_s, double step_s) {
  if (std::abs(model_step_s - step_s) <= 1e-9 * step_s) return;
  throw std::invalid_argument(std::string("the ") + what + " model was trained at a step of " +
                              g_text(model_step_s) + " s; the controller predicts at " +
                              g_text(step_s) +
                              " s (set prediction_step_s to the model's, or train anew)");
}
}  // namespace

TrainedModels train_models(const sim::Scenario& scenario_in, const ControllerSpec& spec,
                           TrainedModels given) {
  // The networks learn at the step the controller predicts with.
  const sim::Scenario scenario = at_prediction_step(scenario_in, spec);
  const double step_s = scenario.sample_time_s;
  if (needs_trained_feedforward(spec) && given.feedforward) {
    require_step("feedforward", given.feedforward->sample_time_s, step_s);
  }
  if (spec.kind == ControllerKind::Anpc && spec.predictor == PredictorKind::Neural &&
      given.identifier) {
    require_step("identifier", given.identifier->sample_time_s, step_s);
  }
  // The neural predictor runs through the identifier; a feedforward still to train is trained
  // through it.
  const bool identifier_needed =
      (spec.kind == ControllerKind::Anpc && spec.predictor == PredictorKind::Neural) ||
      (needs_trained_feedforward(spec) && !given.feedforward);
  if (identifier_needed && !given.identifier) given.identifier = train_identifier(scenario);
  if (needs_trained_feedforward(spec) && !given.feedforward) {
    given.feedforward = train_feedforward(scenario, *given.identifier);
  }
  return given;
}

std::unique_ptr<control::Predictor> build_predictor(const ControllerSpec& spec,
                                                    const TrainedModels& models) {
  const control::PredictiveSettings& a = spec.anpc;
  const double step_s = a.step_s(spec.context.sample_time_s);
  if (spec.predictor == PredictorKind::Neural) {
    if (!models.identifier) throw std::invalid_argument("the neural predictor needs an identifier");
    require_step("identifier", models.identifier->sample_time_s, step_s);
    auto identifier =
        std::make_unique<ident::PostureIdentifier>(*models.identifier, spec.adaptation);
    identifier->set_control_phases(a.stride(spec.context.sample_time_s));
    return identifier;
  }
  if (std::abs(step_s - spec.context.sample_time_s) > 1e-9 * step_s) {
    throw std::invalid_argument("the nominal predictor predicts at the sample time (" +
                                g_text(spec.context.sample_time_s) + " s), not at a step of " +
                                g_text(step_s) + " s");
  }
  return std::make_unique<control::NominalPredictor>(
      control::NominalPredictor::Settings{spec.context.nominal, spec.context.sample_time_s, 2});
}

ControllerBundle build_controller(const ControllerSpec& spec, const TrainedModels& models) {
  ControllerBundle b;
  switch (spec.kind) {
    case ControllerKind::Kanayama:
      b.controller = std::make_unique<control::Kanayama>(spec.context, spec.kanayama);
      return b;
    case ControllerKind::LinearMpc:
      b.controller = std::make_unique<control::LinearMpc>(spec.context, spec.linear_mpc);
      return b;
    case ControllerKind::Anpc:
      break;
  }
  // The nominal model is what a user believes the robot is (ControllerSpec::nominal).
  const plant::Parameters& nominal = spec.context.nominal;
  b.predictor = build_predictor(spec, models);
  switch (spec.feedforward) {
    case FeedforwardKind::Neural: {
      if (!models.feedforward) {
        throw std::invalid_argument("the neural feedforward needs a feedforward model");
      }
      control::NeuralFeedforwardSettings ff;
      ff.adapt = spec.adapt_feedforward;
      const control::PredictiveSettings& a = spec.anpc;
      if (a.prediction_step_s > 0) {
        require_step("feedforward", models.feedforward->sample_time_s, a.prediction_step_s);
        ff.stride = a.stride(spec.context.sample_time_s);
      }
      // It adapts through the predictor's torque Jacobian: the neural predictor's when there is
      // one (the bundle keeps it alive beside it).
      control::Predictor* through =
          spec.predictor == PredictorKind::Neural ? b.predictor.get() : nullptr;
      b.feedforward =
          std::make_unique<control::NeuralFeedforward>(*models.feedforward, through, ff);
      break;
    }
    case FeedforwardKind::ModelInverse:
      b.feedforward = std::make_unique<control::ModelInverseFeedforward>(
          nominal, spec.anpc.step_s(spec.context.sample_time_s));
      break;
    case FeedforwardKind::None:
      b.feedforward = std::make_unique<control::ZeroFeedforward>();
      break;
  }
  if (spec.anpc.optimizer == control::Optimizer::RealTimeIteration) {
    b.controller = std::make_unique<control::RealTimeIteration>(spec.context, spec.anpc,
                                                                *b.predictor, *b.feedforward);
  } else {
    b.controller = std::make_unique<control::PredictiveController>(spec.context, spec.anpc,
                                                                   *b.predictor, *b.feedforward);
  }
  return b;
}

std::vector<std::string> start_warnings(const sim::Scenario& scenario, const ControllerSpec& spec,
                                        const trajectory::Trajectory& reference) {
  std::vector<std::string> out;
  char line[400];
  // A start the closed loop counts as lost at once.
  const Pose start = sim::initial_pose(scenario, reference);
  const double start_error_m = (start.head<2>() - reference.pose(0.0).head<2>()).norm();
  if (start_error_m >= scenario.lost_position_error_m) {
    std::snprintf(line, sizeof line,
                  "the robot starts %.3g m from the reference, at or beyond the bound of %.3g m "
                  "at which a run is lost: it is lost at its first sample; move initial_pose or "
                  "raise lost_position_error_m",
                  start_error_m, scenario.lost_position_error_m);
    out.emplace_back(line);
  }
  // The metrics after the transient would have no sample.
  const double run_s = sim::duration(scenario, reference);
  if (run_s < scenario.transient_s - 1e-9) {
    std::snprintf(line, sizeof line,
                  "the run lasts %.3g s, less than the transient of %.3g s: the metrics after "
                  "the transient have no sample (nan); lower transient_s (--transient) or lengthen "
                  "duration_s (--duration)",
                  run_s, scenario.transient_s);
    out.emplace_back(line);
  }
  if (spec.kind == ControllerKind::Anpc) {
    const control::PredictiveSettings& a = spec.anpc;
    const double step_s = a.step_s(spec.context.sample_time_s);
    const double horizon_s = a.horizon * step_s;
    const double settling_s = std::max(
        kShortestHorizon_s,
        settling_time_at_limits(spec.context.nominal, scenario.robot.limits, spec.context.motion));
    if (horizon_s < settling_s - 1e-9) {
      std::snprintf(line, sizeof line,
                    "the horizon is %.3g s (%d steps of %.3g s), shorter than the robot's settling "
                    "time, %.3g s: set horizon_s (--horizon-s) to at least that, or horizon "
                    "(-N) to %d steps",
                    horizon_s, a.horizon, step_s, settling_s,
                    static_cast<int>(std::ceil(settling_s / step_s - 1e-9)));
      out.emplace_back(line);
    }
  }
  // The reference's peak speeds over the window, on the sample grid.
  const double ts = scenario.sample_time_s;
  const int window = std::max(1, static_cast<int>(std::lround(kReferenceSpeedWindow_s / ts)));
  const double duration_s = scenario.duration_s.value_or(reference.lap_s());
  const double span_s = window * ts;
  double peak_v = 0.0, peak_omega = 0.0;
  for (int k = 0; (k + window) * ts <= duration_s + 1e-9 && k < sim::kMostSamples; ++k) {
    const Pose from = reference.pose(k * ts), to = reference.pose((k + window) * ts);
    peak_v = std::max(peak_v, (to.head<2>() - from.head<2>()).norm() / span_s);
    peak_omega = std::max(peak_omega, std::abs(to.z() - from.z()) / span_s);
  }
  // A peak above its limit: the figures, and the setting.
  const auto above_limit = [&](double peak, double limit, const char* what, const char* unit,
                               const char* key, const char* flag) {
    if (!(peak > limit * (1 + 1e-9))) return;
    std::snprintf(line, sizeof line,
                  "the reference %s %.3g %s (over %.3g s), above the limit of %.3g %s: the robot "
                  "cannot follow it; raise %s (%s) or slow the reference",
                  what, peak, unit, span_s, limit, unit, key, flag);
    out.emplace_back(line);
  };
  const control::MotionLimits& m = spec.context.motion;
  above_limit(peak_v, m.max_speed_mps, "reaches", "m/s", "max_speed_mps", "--max-speed");
  above_limit(peak_omega, m.max_angular_speed_radps, "turns at", "rad/s", "max_angular_speed_radps",
              "--max-angular-speed");
  return out;
}

void lift_adaptation_holds(const ident::PredictionCheck& check, ControllerSpec& spec,
                           std::vector<std::string>& warnings) {
  control::PredictiveSettings& a = spec.anpc;
  // Predicting that the robot stays where it is scores a relative error of 1.
  constexpr double kStandingStill = 1.0;
  if (check.relative_error() < kStandingStill || !spec.adaptation.enabled ||
      (!a.adapt_hold_at_limits && !std::isfinite(a.adapt_hold_error_m))) {
    return;
  }
  a.adapt_hold_at_limits = false;
  a.adapt_hold_error_m = std::numeric_limits<double>::infinity();
  char text[320];
  std::snprintf(text, sizeof text,
                "the identifier predicts no better than standing still (an error of %.2g of "
                "the distance covered, %d samples ahead): its online adaptation runs from the "
                "first sample, without the holds at the limits and over the start "
                "(adapt_hold_at_limits, adapt_hold_error_m)",
                check.relative_error(), check.steps);
  warnings.emplace_back(text);
}

void keep_speed_weights(const ident::PredictionCheck& check, ControllerSpec& spec,
                        std::vector<std::string>& warnings) {
  control::PredictiveSettings& a = spec.anpc;
  if (spec.kind != ControllerKind::Anpc || spec.predictor != PredictorKind::Neural ||
      a.speed_weight_after_start >= 1.0 || (a.q_v <= 0.0 && a.q_omega <= 0.0) ||
      check.relative_error() <= kSpeedWeightsDropBelow) {
    return;
  }
  a.speed_weight_after_start = 1.0;
  char text[320];
  std::snprintf(text, sizeof text,
                "the identifier's error %d samples ahead is %.2g of the distance covered (more "
                "than %.2g): the speed weights stay in full after the start "
                "(speed_weight_after_start)",
                check.steps, check.relative_error(), kSpeedWeightsDropBelow);
  warnings.emplace_back(text);
}

Run run(const sim::Scenario& scenario, const trajectory::Trajectory& reference,
        const ControllerSpec& spec_in, const TrainedModels& given) {
  Run result;
  result.spec = spec_in;
  sim::require_sample_count(sim::duration(scenario, reference), scenario.sample_time_s);
  result.spec.apply_scenario(scenario);
  // Settings the controller would refuse are refused before the networks are trained for it.
  result.spec.context.validate();
  if (result.spec.kind == ControllerKind::Anpc) {
    result.spec.anpc.validate(result.spec.context.sample_time_s);
  }
  result.warnings = start_warnings(scenario, result.spec, reference);
  result.models = train_models(scenario, result.spec, given);
  if (needs_trained_identifier(result.spec) && result.models.identifier) {
    result.identifier_check = ident::check_predictions(
        *result.models.identifier, validation_set(at_prediction_step(scenario, result.spec)),
        result.spec.anpc.horizon);
    lift_adaptation_holds(*result.identifier_check, result.spec, result.warnings);
    keep_speed_weights(*result.identifier_check, result.spec, result.warnings);
  }
  ControllerBundle bundle = build_controller(result.spec, result.models);
  result.run = sim::run_closed_loop(sim::closed_loop_settings(scenario, reference), reference,
                                    *bundle.controller);
  if (const auto* identifier =
          dynamic_cast<const ident::PostureIdentifier*>(bundle.predictor.get());
      identifier && identifier->adaptation().enabled) {
    result.adaptation_updates = identifier->adaptation_updates();
    result.changes_detected = identifier->changes_detected();
  }
  return result;
}

Run run(const sim::Scenario& scenario, const ControllerSpec& spec, const TrainedModels& given) {
  const auto reference = sim::make_trajectory(scenario.trajectory);
  return run(scenario, *reference, spec, given);
}

}  // namespace anpc::recipe
