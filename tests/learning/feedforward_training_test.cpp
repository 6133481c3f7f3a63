// The feedforward controller's offline training (section III.B, eqs. 23-33 through the
// identifier, fig. 6): its gradient against finite differences, training lowers the loss and is
// deterministic, bad settings are rejected, and the training references respect their limits.

#include "anpc/learning/feedforward_training.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "../ident/test_models.hpp"
#include "anpc/ident/identifier.hpp"
#include "anpc_test/finite_difference.hpp"
#include "feedforward_models.hpp"

namespace {

using namespace anpc;
using control::FeedforwardInputs;
using control::FeedforwardModel;
using learning::FeedforwardTrainingSettings;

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
  const FeedforwardTrainingSettings s = anpc_test::small_feedforward_settings(c.inputs);
  const auto data = learning::generate_feedforward_references(s, 0.5, 17);
  FeedforwardModel model = anpc_test::random_feedforward(data, s, c.direct);

  Eigen::VectorXd analytic;
  const double loss = learning::feedforward_loss(identifier, model, data, s, &analytic);
  EXPECT_DOUBLE_EQ(loss, learning::feedforward_loss(identifier, model, data, s));
  const auto f = [&](const Eigen::VectorXd& p) {
    FeedforwardModel m = model;
    m.network.set_parameters(p);
    return learning::feedforward_loss(identifier, m, data, s);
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

// ---- Training ------------------------------------------------------------------------------

using Trained = anpc_test::TrainedFeedforward;

TEST_F(Trained, TrainingLowersTheLoss) {
  EXPECT_EQ(result_->epochs, FeedforwardTrainingSettings{}.epochs);
  // Measured: 3.4e-4 -> 3.8e-6 (training), 2.3e-4 -> 3.6e-6 (validation).
  EXPECT_LT(result_->final_loss, 0.05 * result_->initial_loss);
  EXPECT_LT(result_->validation_loss, 0.05 * result_->initial_validation_loss);
  EXPECT_NO_THROW(result_->model.validate());
}

TEST_F(Trained, TrainingIsDeterministic) {
  const ident::PostureIdentifier identifier(*identifier_model_);
  FeedforwardTrainingSettings s;
  s.references = 6;
  s.samples_per_reference = 20;
  s.epochs = 40;
  int calls = 0;
  const auto a = learning::train_feedforward(identifier, s,
                                             [&](const learning::FeedforwardTrainingProgress& p) {
                                               ++calls;
                                               EXPECT_TRUE(std::isfinite(p.training_loss));
                                               EXPECT_EQ(p.epochs, s.epochs);
                                             });
  EXPECT_EQ(calls, s.epochs / s.validation_every);
  EXPECT_LT(a.final_loss, a.initial_loss);
  const auto b = learning::train_feedforward(identifier, s);
  EXPECT_EQ(a.model.network.parameters(), b.model.network.parameters());  // same seed
  s.seed = 2;
  const auto c = learning::train_feedforward(identifier, s);
  EXPECT_NE(a.model.network.parameters(), c.model.network.parameters());
}

TEST(FeedforwardTraining, RejectsBadSettings) {
  const ident::PostureIdentifier identifier(
      anpc_test::random_model(ident::ModelForm::Increment, ident::IncrementCoordinates::Arc, 4));
  FeedforwardTrainingSettings s;
  s.references = 0;
  EXPECT_THROW((void)learning::train_feedforward(identifier, s), std::invalid_argument);
  s = {};
  s.max_speed_mps = 0.01;  // below min_speed_mps
  EXPECT_THROW((void)learning::train_feedforward(identifier, s), std::invalid_argument);
}

TEST(FeedforwardReferences, StayWithinTheSpeedAndTurnRateLimits) {
  FeedforwardTrainingSettings s;
  const auto data = learning::generate_feedforward_references(s, 0.5, 9);
  ASSERT_EQ(data.references.size(), static_cast<std::size_t>(s.references));
  double fastest = 0.0, slowest = 1e9, sharpest = 0.0;
  for (const auto& r : data.references) {
    ASSERT_EQ(r.size(), static_cast<std::size_t>(s.samples_per_reference) + 3);
    double peak = 0.0;
    for (std::size_t k = 1; k < r.size(); ++k) {
      peak = std::max(peak, (r[k] - r[k - 1]).head<2>().norm() / 0.5);
      sharpest = std::max(sharpest, std::abs(r[k].z() - r[k - 1].z()) / 0.5);
    }
    fastest = std::max(fastest, peak);
    slowest = std::min(slowest, peak);
  }
  EXPECT_LE(fastest, s.max_speed_mps * 1.01);
  EXPECT_GT(fastest, 0.5 * s.max_speed_mps);  // the range is covered
  EXPECT_LT(slowest, 0.1);
  EXPECT_LE(sharpest, s.max_turn_rate_radps * 1.01);
}

}  // namespace
