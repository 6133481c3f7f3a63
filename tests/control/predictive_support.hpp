#pragma once
// Shared set-up of the predictive controller's tests: the default settings of `anpc track`, a
// neural identifier trained as `anpc track` trains it, and a controller with what it owns.

#include <memory>
#include <utility>

#include "anpc/control/feedforward.hpp"
#include "anpc/control/nominal_predictor.hpp"
#include "anpc/control/predictive_controller.hpp"
#include "anpc/ident/data.hpp"
#include "anpc/ident/identifier.hpp"
#include "anpc/ident/training.hpp"
#include "anpc/recipe/controller_spec.hpp"
#include "anpc/sim/scenario.hpp"

namespace anpc_test {

/// The controller settings of `anpc track` for a scenario (recipe::tuned_controller with the
/// scenario's sampling time and limits).
inline anpc::recipe::ControllerSpec track_spec(
    const anpc::sim::Scenario& s,
    anpc::recipe::PredictorKind predictor = anpc::recipe::PredictorKind::Nominal) {
  anpc::recipe::ControllerSpec spec = anpc::recipe::tuned_controller();
  spec.predictor = predictor;  // the nominal predictor predicts at the sample time
  spec.apply_scenario(s);
  return spec;
}
/// Its anpc settings and its context.
inline anpc::control::PredictiveSettings track_settings(
    const anpc::sim::Scenario& s,
    anpc::recipe::PredictorKind predictor = anpc::recipe::PredictorKind::Nominal) {
  return track_spec(s, predictor).anpc;
}
inline anpc::control::ControlContext track_context(
    const anpc::sim::Scenario& s,
    anpc::recipe::PredictorKind predictor = anpc::recipe::PredictorKind::Nominal) {
  return track_spec(s, predictor).context;
}

/// A neural identifier trained on the nominal, disturbance-free plant with the defaults, as
/// `anpc track` does without --model (apps/tool/track.cpp); `samples` torque samples, the torque
/// history chosen from the data unless `torque_history` is given.
inline anpc::ident::IdentifierModel trained_identifier(int samples = 1000, std::uint64_t seed = 1,
                                                       int torque_history = 0) {
  anpc::ident::DataSettings data;
  data.samples = samples;
  data.seed = seed;
  const anpc::ident::IdentificationData training = anpc::ident::generate_data(data);
  data.seed = anpc::ident::validation_seed(seed);
  const anpc::ident::IdentificationData validation = anpc::ident::generate_data(data);
  anpc::ident::TrainingSettings settings;
  settings.seed = seed;
  settings.torque_history = torque_history;
  return anpc::ident::train(training, validation, settings).model;
}

/// A nominal predictor with the paper's parameters.
inline anpc::control::NominalPredictor nominal_predictor(double ts_s = 0.5) {
  anpc::control::NominalPredictor::Settings s;
  s.sample_time_s = ts_s;
  return anpc::control::NominalPredictor(s);
}

}  // namespace anpc_test
