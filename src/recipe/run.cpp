#include "anpc/recipe/run.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "anpc/control/baselines/kanayama.hpp"
#include "anpc/control/baselines/linear_mpc.hpp"
#include "anpc/control/nominal_predictor.hpp"
#include "anpc/control/predictive_controller.hpp"
#include "anpc/ident/identifier.hpp"

namespace anpc::recipe {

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

namespace {
ident::IdentificationData identification_set(const sim::Scenario& scenario, bool validation) {
  ident::DataSettings data = identification_data_settings(scenario, 1000);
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

TrainedModels train_models(const sim::Scenario& scenario, const ControllerSpec& spec,
                           TrainedModels given) {
  if (needs_trained_feedforward(spec) && given.feedforward &&
      std::abs(given.feedforward->sample_time_s - scenario.sample_time_s) > 1e-12) {
    throw std::invalid_argument("the feedforward model was trained at Ts = " +
                                std::to_string(given.feedforward->sample_time_s) +
                                " s, the scenario samples at " +
                                std::to_string(scenario.sample_time_s) + " s");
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
  if (spec.predictor == PredictorKind::Neural) {
    if (!models.identifier) throw std::invalid_argument("the neural predictor needs an identifier");
    return std::make_unique<ident::PostureIdentifier>(*models.identifier, spec.adaptation);
  }
  return std::make_unique<control::NominalPredictor>(
      control::NominalPredictor::Settings{spec.nominal, spec.anpc.sample_time_s, 2});
}

ControllerBundle build_controller(const ControllerSpec& spec, const TrainedModels& models) {
  ControllerBundle b;
  switch (spec.kind) {
    case ControllerKind::Kanayama:
      b.controller = std::make_unique<control::Kanayama>(spec.kanayama);
      return b;
    case ControllerKind::LinearMpc:
      b.controller = std::make_unique<control::LinearMpc>(spec.linear_mpc);
      return b;
    case ControllerKind::Anpc:
      break;
  }
  // The nominal model is what a user believes the robot is (ControllerSpec::nominal).
  const plant::Parameters& nominal = spec.nominal;
  b.predictor = build_predictor(spec, models);
  switch (spec.feedforward) {
    case FeedforwardKind::Neural: {
      if (!models.feedforward) {
        throw std::invalid_argument("the neural feedforward needs a feedforward model");
      }
      control::NeuralFeedforwardSettings ff;
      ff.adapt = spec.adapt_feedforward;
      // It adapts through the predictor's torque Jacobian: the neural predictor's when there is
      // one (the bundle keeps it alive beside it).
      control::Predictor* through =
          spec.predictor == PredictorKind::Neural ? b.predictor.get() : nullptr;
      b.feedforward =
          std::make_unique<control::NeuralFeedforward>(*models.feedforward, through, ff);
      break;
    }
    case FeedforwardKind::ModelInverse:
      b.feedforward =
          std::make_unique<control::ModelInverseFeedforward>(nominal, spec.anpc.sample_time_s);
      break;
    case FeedforwardKind::None:
      b.feedforward = std::make_unique<control::ZeroFeedforward>();
      break;
  }
  b.controller =
      std::make_unique<control::PredictiveController>(spec.anpc, *b.predictor, *b.feedforward);
  return b;
}

Run run(const sim::Scenario& scenario, const trajectory::Trajectory& reference,
        const ControllerSpec& spec_in, const TrainedModels& given) {
  Run result;
  result.spec = spec_in;
  result.spec.apply_scenario(scenario);
  result.models = train_models(scenario, result.spec, given);
  ControllerBundle bundle = build_controller(result.spec, result.models);
  if (needs_trained_identifier(result.spec) && result.models.identifier) {
    result.identifier_check = ident::check_predictions(
        *result.models.identifier, validation_set(scenario), result.spec.anpc.horizon);
  }
  result.run = sim::run_closed_loop(sim::closed_loop_settings(scenario, reference), reference,
                                    *bundle.controller);
  if (const auto* identifier =
          dynamic_cast<const ident::PostureIdentifier*>(bundle.predictor.get());
      identifier && identifier->adaptation().enabled) {
    result.adaptation_updates = identifier->adaptation_updates();
  }
  return result;
}

Run run(const sim::Scenario& scenario, const ControllerSpec& spec, const TrainedModels& given) {
  const auto reference = sim::make_trajectory(scenario.trajectory);
  return run(scenario, *reference, spec, given);
}

}  // namespace anpc::recipe
