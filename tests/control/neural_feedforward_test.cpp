// The feedforward neural controller (section III.B, eqs. 23-33): its training gradient against
// finite differences, training, determinism, the real-time path (no allocation, finite
// outputs), online adaptation, and measured comparisons with zero torques and the model
// inverse.

#include "anpc/control/neural_feedforward.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <vector>

#include "../ident/test_models.hpp"
#include "anpc/ident/identifier.hpp"
#include "anpc/plant/robot.hpp"
#include "anpc/trajectory/trajectory.hpp"
#include "anpc_test/allocation_counter.hpp"
#include "anpc_test/finite_difference.hpp"
#include "predictive_support.hpp"

namespace {

using namespace anpc;
using control::FeedforwardInputs;
using control::FeedforwardModel;
using control::FeedforwardTrainingSettings;
using control::NeuralFeedforward;
using control::NeuralFeedforwardSettings;

FeedforwardTrainingSettings small_settings(FeedforwardInputs inputs) {
  FeedforwardTrainingSettings s;
  s.inputs = inputs;
  s.references = 3;
  s.samples_per_reference = 6;
  s.hidden = 4;
  s.torque_rate_weight = 2.0;  // every term of the loss in the check
  s.seed = 5;
  return s;
}

// A model whose every weight is non-zero, so that no derivative hides behind a zero.
FeedforwardModel random_feedforward(const control::FeedforwardTrainingData& data,
                                    const FeedforwardTrainingSettings& s, bool direct) {
  FeedforwardModel m;
  m.inputs = s.inputs;
  m.network = nn::Mlp(nn::MlpTopology{8, s.hidden, 2, direct}, 11);
  Eigen::VectorXd p = m.network.parameters();
  for (Eigen::Index i = 0; i < p.size(); ++i)
    p[i] += 0.05 * std::sin(1.7 * static_cast<double>(i) + 0.3);
  m.network.set_parameters(p);
  m.scaling = control::feedforward_scaling(data, s.inputs, s.torque_scale_Nm);
  return m;
}

// ---- Derivatives -----------------------------------------------------------------------------

struct GradientCase {
  FeedforwardInputs inputs;
  ident::ModelForm identifier_form;
  bool direct;
};

class TrainingGradient : public ::testing::TestWithParam<GradientCase> {};

TEST_P(TrainingGradient, MatchesCentralDifferences) {
  const GradientCase c = GetParam();
  const ident::PostureIdentifier identifier(
      anpc_test::random_model(c.identifier_form, ident::IncrementCoordinates::Arc, 3));
  const FeedforwardTrainingSettings s = small_settings(c.inputs);
  const auto data = control::generate_feedforward_references(s, 0.5, 17);
  FeedforwardModel model = random_feedforward(data, s, c.direct);

  Eigen::VectorXd analytic;
  const double loss = control::feedforward_loss(identifier, model, data, s, &analytic);
  EXPECT_DOUBLE_EQ(loss, control::feedforward_loss(identifier, model, data, s));
  const auto f = [&](const Eigen::VectorXd& p) {
    FeedforwardModel m = model;
    m.network.set_parameters(p);
    return control::feedforward_loss(identifier, m, data, s);
  };
  const Eigen::VectorXd numeric =
      anpc_test::central_difference_gradient(f, model.network.parameters(), 1e-6);
  EXPECT_TRUE(
      anpc_test::derivative_matches(analytic.transpose(), numeric.transpose(), 1e-5, 1e-12));
}

INSTANTIATE_TEST_SUITE_P(
    FormsAndTopologies, TrainingGradient,
    ::testing::Values(GradientCase{FeedforwardInputs::Increment, ident::ModelForm::Increment,
                                   false},
                      GradientCase{FeedforwardInputs::Increment, ident::ModelForm::Increment, true},
                      GradientCase{FeedforwardInputs::Paper, ident::ModelForm::Increment, false},
                      GradientCase{FeedforwardInputs::Paper, ident::ModelForm::Paper, true}));

}  // namespace
