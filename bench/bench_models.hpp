#pragma once
// What the benchmarks share: the identifier `anpc track` trains without --model (1000 samples,
// the default training, so the default 7-6-3 increment topology with D), trained once per
// process, and the controller settings of `anpc track` (recipe::tuned_controller).

#include "anpc/control/neural_feedforward.hpp"
#include "anpc/control/predictive_controller.hpp"
#include "anpc/ident/data.hpp"
#include "anpc/ident/identifier.hpp"
#include "anpc/ident/training.hpp"
#include "anpc/learning/feedforward_training.hpp"
#include "anpc/recipe/controller_spec.hpp"
#include "anpc/sim/scenario.hpp"

namespace anpc::bench {

inline const ident::IdentifierModel& trained_identifier() {
  static const ident::IdentifierModel model = [] {
    ident::DataSettings data;
    data.samples = 1000;
    const ident::IdentificationData training = ident::generate_data(data);
    data.seed = ident::validation_seed(data.seed);
    const ident::IdentificationData validation = ident::generate_data(data);
    return ident::train(training, validation, ident::TrainingSettings{}).model;
  }();
  return model;
}

/// The feedforward MLP `anpc track` trains through that identifier (the default training).
inline const control::FeedforwardModel& trained_feedforward() {
  static const control::FeedforwardModel model =
      learning::train_feedforward(ident::PostureIdentifier(trained_identifier())).model;
  return model;
}

/// recipe::tuned_controller() with the paper lemniscate's sampling time and limits.
inline control::PredictiveSettings track_settings(int horizon, control::Optimizer optimizer) {
  recipe::ControllerSpec spec = recipe::tuned_controller();
  spec.anpc.horizon = horizon;
  spec.anpc.optimizer = optimizer;
  spec.apply_scenario(sim::paper_lemniscate());
  return spec.anpc;
}
/// The context `anpc track` gives the controller on the paper's lemniscate.
inline control::ControlContext track_context() {
  recipe::ControllerSpec spec = recipe::tuned_controller();
  spec.apply_scenario(sim::paper_lemniscate());
  return spec.context;
}

}  // namespace anpc::bench
