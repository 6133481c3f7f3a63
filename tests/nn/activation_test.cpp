#include "anpc/nn/activation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "anpc_test/eigen_assert.hpp"
#include "anpc_test/finite_difference.hpp"

namespace {
using anpc::nn::bipolar_sigmoid;
using anpc::nn::bipolar_sigmoid_derivative_from_output;

TEST(BipolarSigmoid, IsEquation67) {
  for (double net : {-5.0, -1.3, -0.2, 0.0, 0.04, 0.83, 2.5, 7.0}) {
    EXPECT_NEAR(bipolar_sigmoid(net), 2.0 / (1.0 + std::exp(-net)) - 1.0, 1e-15) << net;
  }
  EXPECT_EQ(bipolar_sigmoid(0.0), 0.0);
  EXPECT_DOUBLE_EQ(bipolar_sigmoid(-1.7), -bipolar_sigmoid(1.7));  // odd
}

TEST(BipolarSigmoid, SaturatesWithoutOverflow) {
  EXPECT_EQ(bipolar_sigmoid(800.0), 1.0);
  EXPECT_EQ(bipolar_sigmoid(-800.0), -1.0);
  EXPECT_EQ(bipolar_sigmoid_derivative_from_output(bipolar_sigmoid(800.0)), 0.0);
}

TEST(BipolarSigmoid, DerivativeIsEquation68) {
  for (double net : {-3.0, -0.7, 0.0, 0.3, 1.9}) {
    const Eigen::VectorXd at = Eigen::VectorXd::Constant(1, net);
    const Eigen::VectorXd numeric = anpc_test::central_difference_gradient(
        [](const Eigen::VectorXd& x) { return bipolar_sigmoid(x[0]); }, at);
    const Eigen::MatrixXd analytic = Eigen::MatrixXd::Constant(
        1, 1, bipolar_sigmoid_derivative_from_output(bipolar_sigmoid(net)));
    EXPECT_TRUE(anpc_test::derivative_matches(analytic, numeric)) << net;
  }
  EXPECT_EQ(bipolar_sigmoid_derivative_from_output(0.0), 0.5);  // slope at the origin
}

TEST(BipolarSigmoid, ArrayFormsMatchScalar) {
  const Eigen::ArrayXd net = Eigen::ArrayXd::LinSpaced(9, -4.0, 4.0);
  const Eigen::ArrayXd h = bipolar_sigmoid(net);
  const Eigen::ArrayXd slope = bipolar_sigmoid_derivative_from_output(h);
  for (Eigen::Index i = 0; i < net.size(); ++i) {
    EXPECT_NEAR(h[i], bipolar_sigmoid(net[i]), 5e-16);
    EXPECT_DOUBLE_EQ(slope[i], bipolar_sigmoid_derivative_from_output(h[i]));
  }
}

// The coefficient-wise form (SIMD e^(-net), what the networks use) against libm's tanh on a dense
// grid that covers the linear range, the knee and saturation, and at the extremes.
TEST(BipolarSigmoid, ArrayFormIsAccurateEverywhere) {
  const Eigen::ArrayXd net = Eigen::ArrayXd::LinSpaced(200001, -60.0, 60.0);
  const Eigen::ArrayXd h = bipolar_sigmoid(net);
  double worst = 0.0;
  for (Eigen::Index i = 0; i < net.size(); ++i) {
    worst = std::max(worst, std::abs(h[i] - std::tanh(0.5 * net[i])));
  }
  EXPECT_LE(worst, 5e-16);
  EXPECT_GT(worst, 0.0);  // it is not libm's tanh: the test measures something
  Eigen::Array<double, 6, 1> extreme;
  extreme << -1e308, -800.0, -709.0, 709.0, 800.0, 1e308;
  const Eigen::Array<double, 6, 1> saturated = bipolar_sigmoid(extreme);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(saturated[i], extreme[i] < 0 ? -1.0 : 1.0) << extreme[i];
  const Eigen::Array<double, 3, 1> tiny = bipolar_sigmoid(Eigen::Array3d(-1e-300, 0.0, 1e-300));
  EXPECT_LE(tiny.abs().maxCoeff(), 5e-16);
}
}  // namespace
