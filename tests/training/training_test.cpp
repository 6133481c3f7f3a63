// The shared pieces of offline training: Adam's and gradient descent's steps against steps
// worked by hand, gradient clipping, the learning-rate schedule's values in both arithmetics,
// early stopping keeping the best parameters and running out of patience, the validation seed,
// and the loop that joins them.

#include "anpc/training/training.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace {

using namespace anpc::training;

TEST(Optimiser, AdamStepsAsWorkedByHand) {
  Optimiser adam(Method::Adam, 2);
  Eigen::VectorXd p = Eigen::Vector2d(1.0, -2.0);
  const Eigen::VectorXd g = Eigen::Vector2d(0.5, -4.0);
  // Step 1: m = 0.1 g, v = 0.001 g^2; bias-corrected they are g and g^2, so each parameter moves
  // by the rate against the sign of its gradient (up to epsilon).
  adam.step(p, g, 0.01);
  EXPECT_NEAR(p[0], 1.0 - 0.01, 1e-12);
  EXPECT_NEAR(p[1], -2.0 + 0.01, 1e-12);
  // Step 2 with another gradient: m = 0.09 g1 + 0.1 g2, v = 0.000999 g1^2 + 0.001 g2^2,
  // corrections 1 - 0.9^2 = 0.19 and 1 - 0.999^2 = 0.001999.
  adam.step(p, Eigen::Vector2d(-1.0, 2.0), 0.1);
  const double m0 = (0.09 * 0.5 + 0.1 * -1.0) / 0.19;
  const double v0 = (0.000999 * 0.25 + 0.001 * 1.0) / 0.001999;
  const double m1 = (0.09 * -4.0 + 0.1 * 2.0) / 0.19;
  const double v1 = (0.000999 * 16.0 + 0.001 * 4.0) / 0.001999;
  EXPECT_NEAR(p[0], 0.99 - 0.1 * m0 / std::sqrt(v0), 1e-12);
  EXPECT_NEAR(p[1], -1.99 - 0.1 * m1 / std::sqrt(v1), 1e-12);
  EXPECT_EQ(adam.steps(), 2);
}

TEST(Optimiser, GradientDescentStepsAgainstTheGradient) {
  Optimiser gd(Method::GradientDescent, 2);
  Eigen::VectorXd p = Eigen::Vector2d(1.0, -2.0);
  gd.step(p, Eigen::Vector2d(0.5, -4.0), 0.1);
  EXPECT_DOUBLE_EQ(p[0], 1.0 - 0.05);
  EXPECT_DOUBLE_EQ(p[1], -2.0 + 0.4);
  EXPECT_THROW(gd.step(p, Eigen::VectorXd::Zero(3), 0.1), std::invalid_argument);
}

TEST(ClipGradient, ShortensOnlyLongGradients) {
  Eigen::VectorXd g = Eigen::Vector2d(3.0, 4.0);
  clip_gradient(g, 10.0);
  EXPECT_EQ(g, Eigen::Vector2d(3.0, 4.0));
  clip_gradient(g, 1.0);
  EXPECT_NEAR(g[0], 0.6, 1e-15);
  EXPECT_NEAR(g[1], 0.8, 1e-15);
}

TEST(GeometricSchedule, DecaysFromTheFirstToTheLastEpoch) {
  for (const auto arithmetic :
       {GeometricSchedule::Arithmetic::Power, GeometricSchedule::Arithmetic::Product}) {
    const GeometricSchedule s{1e-2, 1e-4, arithmetic};
    EXPECT_EQ(s.rate(0, 5), 1e-2);
    EXPECT_NEAR(s.rate(2, 5), 1e-3, 1e-15);  // the geometric middle
    EXPECT_NEAR(s.rate(4, 5), 1e-4, 1e-16);
    EXPECT_NEAR(s.rate(1, 5) / s.rate(0, 5), std::sqrt(0.1), 1e-14);
    EXPECT_EQ(s.rate(0, 1), 1e-2);  // one epoch: the initial rate
    EXPECT_EQ(s.rate(0, 0), 1e-2);
  }
  // The two differ at most in the last bits.
  const GeometricSchedule power{3e-3, 3e-4, GeometricSchedule::Arithmetic::Power};
  const GeometricSchedule product{3e-3, 3e-4, GeometricSchedule::Arithmetic::Product};
  for (int e = 0; e < 300; ++e) {
    EXPECT_NEAR(product.rate(e, 300), power.rate(e, 300), 1e-12 * power.rate(e, 300));
  }
}

TEST(ValidationDue, EveryFewEpochsAndAtTheLast) {
  std::vector<int> due;
  for (int e = 1; e <= 10; ++e) {
    if (validation_due(e, 10, 4)) due.push_back(e);
  }
  EXPECT_EQ(due, (std::vector<int>{4, 8, 10}));
}

TEST(EarlyStopping, KeepsTheBestAndRunsOutOfPatience) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EarlyStopping stopping(Eigen::VectorXd::Constant(1, 0.0), 5.0, 2);
  EXPECT_FALSE(stopping.check(Eigen::VectorXd::Constant(1, 1.0), 3.0));  // better: kept
  EXPECT_FALSE(stopping.check(Eigen::VectorXd::Constant(1, 2.0), 4.0));  // worse: one check
  EXPECT_FALSE(stopping.check(Eigen::VectorXd::Constant(1, 3.0), 2.0));  // better: count reset
  EXPECT_FALSE(stopping.check(Eigen::VectorXd::Constant(1, 4.0), nan));  // not finite: worse
  EXPECT_TRUE(stopping.check(Eigen::VectorXd::Constant(1, 5.0), 2.0));   // equal is no progress
  EXPECT_EQ(stopping.best_parameters()[0], 3.0);
  EXPECT_EQ(stopping.best_loss(), 2.0);
  EarlyStopping patient(Eigen::VectorXd::Constant(1, 0.0), 1.0);  // patience 0: never stops
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(patient.check(Eigen::VectorXd::Constant(1, 1.0), 9.0));
  EXPECT_EQ(patient.best_parameters()[0], 0.0);
}

TEST(ValidationSeed, FlipsTheStreamsBits) {
  EXPECT_EQ(validation_seed(1, 0xF0), 0xF1u);
  EXPECT_EQ(validation_seed(validation_seed(7, 0x5A5A), 0x5A5A), 7u);
  EXPECT_NE(validation_seed(7, 0x1), validation_seed(7, 0x2));
}

// Gradient descent from 0 towards 2 on 1/2 (p - 2)^2; the validation loss (p - 1)^2 is lowest
// where the path passes 1, so the kept parameter is the one closest to 1 among the checks.
TEST(Descend, EndsWithTheBestValidationParameters) {
  Eigen::VectorXd p = Eigen::VectorXd::Zero(1);
  DescentSettings s;
  s.method = Method::GradientDescent;
  s.epochs = 20;
  s.learning_rate = {0.2, 0.2, GeometricSchedule::Arithmetic::Power};
  s.validation_every = 1;
  std::vector<double> checked;
  const DescentResult r = descend(
      p,
      [&](Eigen::VectorXd* gradient) {
        if (gradient) *gradient = p.array() - 2.0;
        return 0.5 * (p[0] - 2.0) * (p[0] - 2.0);
      },
      [&] { return (p[0] - 1.0) * (p[0] - 1.0); }, s,
      [&](const DescentProgress& q) {
        EXPECT_EQ(q.epochs, 20);
        checked.push_back(q.validation_loss);
      });
  EXPECT_EQ(r.epochs, 20);
  ASSERT_EQ(checked.size(), 20u);
  EXPECT_EQ(r.first_loss, 2.0);
  EXPECT_EQ(r.initial_validation_loss, 1.0);
  // p(k) = 2 - 2 0.8^k: closest to 1 at k = 3 (0.976).
  EXPECT_NEAR(p[0], 2.0 - 2.0 * std::pow(0.8, 3), 1e-12);
  EXPECT_EQ(r.best_validation_loss, checked[2]);
  EXPECT_EQ(r.final_loss, 0.5 * (p[0] - 2.0) * (p[0] - 2.0));
}

TEST(Descend, StopsBeforeANonFiniteStepAndOnPatience) {
  Eigen::VectorXd p = Eigen::VectorXd::Zero(1);
  DescentSettings s;
  s.epochs = 10;
  int calls = 0;
  const auto nan_at_third = [&](Eigen::VectorXd* gradient) {
    if (gradient) {
      ++calls;
      gradient->setConstant(calls == 3 ? std::numeric_limits<double>::quiet_NaN() : 1.0);
    }
    return 1.0;
  };
  const DescentResult r = descend(
      p, nan_at_third, [&] { return -p[0]; }, s);
  EXPECT_EQ(r.epochs, 2);
  // Patience 2 on a validation loss that only rises: two checks, then stop, the start kept.
  p.setZero();
  s.patience = 2;
  const DescentResult q = descend(
      p,
      [&](Eigen::VectorXd* gradient) {
        if (gradient) gradient->setConstant(1.0);
        return 1.0;
      },
      [&] { return -p[0]; }, s);
  EXPECT_EQ(q.epochs, 2);
  EXPECT_EQ(p[0], 0.0);
  s.validation_every = 0;
  EXPECT_THROW((void)descend(
                   p, nan_at_third, [] { return 0.0; }, s),
               std::invalid_argument);
}

}  // namespace
