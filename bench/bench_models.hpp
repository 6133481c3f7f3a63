#pragma once
// What the benchmarks share: the identifier `anpc track` trains without --model (1000 samples,
// the default training, so the default 7-6-3 increment topology with D), trained once per
// process, and the controller settings of `anpc track` (apps/cli/controller_spec.cpp
// default_controller_spec, restated here because the benchmarks link the library only).

#include "anpc/control/neural_feedforward.hpp"
#include "anpc/control/predictive_controller.hpp"
#include "anpc/ident/data.hpp"
#include "anpc/ident/identifier.hpp"
#include "anpc/ident/training.hpp"
#include "anpc/learning/feedforward_training.hpp"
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

/// default_controller_spec() with the paper lemniscate's sampling time and limits.
inline control::PredictiveSettings track_settings(int horizon, control::Optimizer optimizer) {
  const sim::Scenario scenario = sim::paper_lemniscate();
  control::PredictiveSettings s;
  s.horizon = horizon;
  s.tail_steps = 2;
  s.q = 100.0;
  s.q_theta = 1.0;
  s.r = 0.1;
  s.r_rate = 1.0;
  s.q_v = 100.0;  // and the default speed limits (control::MotionLimits)
  s.optimizer = optimizer;
  s.max_iterations = 20;
  s.sample_time_s = scenario.sample_time_s;
  s.limits = scenario.robot.limits;
  return s;
}

}  // namespace anpc::bench
