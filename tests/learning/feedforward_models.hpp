#pragma once
// Feedforward models for the tests of the feedforward's training and inference: small random
// ones, and the default training through a trained identifier.

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "../control/predictive_support.hpp"
#include "anpc/control/neural_feedforward.hpp"
#include "anpc/ident/identifier.hpp"
#include "anpc/learning/feedforward_training.hpp"

namespace anpc_test {

/// A small training set-up, with every term of the loss.
inline anpc::learning::FeedforwardTrainingSettings small_feedforward_settings(
    anpc::control::FeedforwardInputs inputs) {
  anpc::learning::FeedforwardTrainingSettings s;
  s.inputs = inputs;
  s.references = 3;
  s.samples_per_reference = 6;
  s.hidden = 4;
  s.torque_rate_weight = 2.0;  // every term of the loss in the check
  s.seed = 5;
  return s;
}

/// A model whose every weight is non-zero, so that no derivative hides behind a zero, scaled
/// for `data`.
inline anpc::control::FeedforwardModel random_feedforward(
    const anpc::learning::FeedforwardTrainingData& data,
    const anpc::learning::FeedforwardTrainingSettings& s, bool direct) {
  anpc::control::FeedforwardModel m;
  m.inputs = s.inputs;
  m.network = anpc::nn::Mlp(anpc::nn::MlpTopology{8, s.hidden, 2, direct}, 11);
  Eigen::VectorXd p = m.network.parameters();
  for (Eigen::Index i = 0; i < p.size(); ++i)
    p[i] += 0.05 * std::sin(1.7 * static_cast<double>(i) + 0.3);
  m.network.set_parameters(p);
  m.scaling = anpc::learning::feedforward_scaling(data, s.inputs, s.torque_scale_Nm);
  return m;
}

// A neural identifier trained as `anpc track` trains it, and the default feedforward training
// through it, once per suite, for the tests that need trained models.
class TrainedFeedforward : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    identifier_model_ = new anpc::ident::IdentifierModel(trained_identifier());
    const anpc::ident::PostureIdentifier identifier(*identifier_model_);
    result_ = new anpc::learning::FeedforwardTrainingResult(
        anpc::learning::train_feedforward(identifier));
    std::cout << "default feedforward training: " << result_->seconds << " s, loss "
              << result_->initial_loss << " -> " << result_->final_loss << ", validation "
              << result_->initial_validation_loss << " -> " << result_->validation_loss << "\n";
  }
  static void TearDownTestSuite() {
    delete identifier_model_;
    delete result_;
  }
  inline static anpc::ident::IdentifierModel* identifier_model_ = nullptr;
  inline static anpc::learning::FeedforwardTrainingResult* result_ = nullptr;
};

}  // namespace anpc_test
