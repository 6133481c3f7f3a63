#include "anpc/nn/mlp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "anpc_test/allocation_counter.hpp"
#include "anpc_test/eigen_assert.hpp"
#include "anpc_test/finite_difference.hpp"
#include "random_values.hpp"

namespace {
using anpc::nn::Mlp;
using anpc::nn::MlpTopology;
using anpc_test::random_vector;
using Eigen::MatrixXd;
using Eigen::VectorXd;

Mlp random_mlp(bool direct, std::uint64_t seed = 5) {
  Mlp mlp({8, 11, 2, direct}, seed);
  mlp.set_parameters(random_vector(mlp.parameter_count(), seed + 60, 0.8));
  return mlp;
}

TEST(Mlp, ForwardMatchesHandComputation) {
  Mlp mlp({2, 2, 1, false});
  mlp.V() << 0.5, -1.0, 0.25, 2.0;
  mlp.Vb() << 0.1, -0.2;
  mlp.W() << 1.5, -2.0;
  mlp.Wb() << 0.3;
  VectorXd hidden(2), output(1);
  mlp.forward(VectorXd{{1.0, 0.5}}, hidden, output);
  // net = (0.5 - 0.5 + 0.1, 0.25 + 1 - 0.2) = (0.1, 1.05);  h = 2 / (1 + e^-net) - 1
  EXPECT_NEAR(hidden[0], 0.049958374957880025, 1e-15);
  EXPECT_NEAR(hidden[1], 0.481549798364308, 1e-15);
  EXPECT_NEAR(output[0], -0.5881620342917959, 1e-15);

  Mlp with_d({2, 2, 1, true});
  with_d.set_parameters((VectorXd(11) << mlp.parameters(), 0.7, -0.4).finished());
  with_d.forward(VectorXd{{1.0, 0.5}}, hidden, output);
  EXPECT_NEAR(output[0], -0.5881620342917959 + 0.7 * 1.0 - 0.4 * 0.5, 1e-15);
}

// The paper's 8-11-2 (a fixed-size forward pass) and 8-10-2 (the dynamic one), with and without
// D, against eqs. 65, 67, 11 written out.
TEST(Mlp, ForwardIsTheEquationsAtEverySize) {
  for (const Eigen::Index hidden_units : {11, 10})
    for (const bool direct : {false, true}) {
      SCOPED_TRACE(::testing::Message() << "8-" << hidden_units << "-2" << (direct ? " D" : ""));
      Mlp mlp({8, hidden_units, 2, direct}, 3);
      mlp.set_parameters(anpc_test::random_vector(mlp.parameter_count(), 4, 0.8));
      const VectorXd input = anpc_test::random_vector(8, 5, 1.0);
      VectorXd hidden(hidden_units), output(2);
      mlp.forward(input, hidden, output);
      const VectorXd h = (0.5 * (mlp.V() * input + mlp.Vb()).array()).tanh().matrix();
      VectorXd o = mlp.W() * h + mlp.Wb();
      if (direct) o += mlp.D() * input;
      EXPECT_MATRIX_NEAR(hidden, h, 1e-15);
      EXPECT_MATRIX_NEAR(output, o, 1e-14);
    }
}

TEST(Mlp, DefaultIsThePapers8x11x2AndSeeded) {
  const Mlp a, b, c({}, 2);
  EXPECT_EQ(a.inputs(), 8);
  EXPECT_EQ(a.hidden(), 11);
  EXPECT_EQ(a.outputs(), 2);
  EXPECT_EQ(a.parameter_count(), 11 * 8 + 11 + 2 * 11 + 2);
  EXPECT_EQ(Mlp({8, 11, 2, true}).parameter_count(), 123 + 16);
  EXPECT_EQ(a.parameters(), b.parameters());
  EXPECT_NE(a.parameters(), c.parameters());
  EXPECT_GT(a.V().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LE(a.V().cwiseAbs().maxCoeff(), std::sqrt(6.0 / 19.0));
  EXPECT_EQ(a.Vb().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_THROW(Mlp({8, 0, 2}), std::invalid_argument);
  Mlp d;
  EXPECT_THROW(d.set_parameters(VectorXd::Zero(5)), std::invalid_argument);
}

TEST(Mlp, ParameterVectorRoundTripAndLayout) {
  Mlp mlp({3, 4, 2, true});
  const VectorXd p = VectorXd::LinSpaced(mlp.parameter_count(), 0.0,
                                         static_cast<double>(mlp.parameter_count() - 1));
  mlp.set_parameters(p);
  EXPECT_EQ(mlp.parameters(), p);
  EXPECT_EQ(mlp.V()(1, 0), 1.0);  // column-major blocks V, Vb, W, Wb, D
  EXPECT_EQ(mlp.V()(0, 1), 4.0);
  EXPECT_EQ(mlp.Vb()[0], 12.0);
  EXPECT_EQ(mlp.W()(1, 0), 17.0);
  EXPECT_EQ(mlp.Wb()[1], 25.0);
  EXPECT_EQ(mlp.D()(1, 2), 31.0);
  mlp.Wb()[0] = -1.0;
  EXPECT_EQ(mlp.parameters()[24], -1.0);
  mlp.mutable_parameters()[0] = 8.0;
  EXPECT_EQ(mlp.V()(0, 0), 8.0);
}

class MlpDerivatives : public ::testing::TestWithParam<bool> {};

TEST_P(MlpDerivatives, InputJacobianMatchesFiniteDifferences) {
  const Mlp mlp = random_mlp(GetParam());
  const VectorXd input = random_vector(8, 1);
  VectorXd hidden(11), output(2);
  mlp.forward(input, hidden, output);
  MatrixXd jacobian(2, 8);
  mlp.d_output_d_input(hidden, jacobian);
  EXPECT_TRUE(anpc_test::check_jacobian(
      [&](const VectorXd& x) {
        VectorXd h(11), o(2);
        mlp.forward(x, h, o);
        return o;
      },
      input, jacobian));
}

TEST_P(MlpDerivatives, BackwardMatchesFiniteDifferences) {
  const Mlp mlp = random_mlp(GetParam());
  const VectorXd input = random_vector(8, 2);
  const VectorXd d_loss_d_output = random_vector(2, 3);
  auto loss_of = [&](const Mlp& m, const VectorXd& x) {  // L = a . O, so dL/dO = a
    VectorXd h(11), o(2);
    m.forward(x, h, o);
    return d_loss_d_output.dot(o);
  };
  VectorXd hidden(11), output(2), d_input(8);
  mlp.forward(input, hidden, output);
  const VectorXd already = VectorXd::Constant(mlp.parameter_count(), -0.5);
  VectorXd gradient = already;
  mlp.backward(input, hidden, d_loss_d_output, d_input, gradient);

  EXPECT_TRUE(anpc_test::derivative_matches(
      d_input, anpc_test::central_difference_gradient(
                   [&](const VectorXd& x) { return loss_of(mlp, x); }, input)));
  Mlp probe = mlp;
  const VectorXd numeric = anpc_test::central_difference_gradient(
      [&](const VectorXd& p) {
        probe.set_parameters(p);
        return loss_of(probe, input);
      },
      mlp.parameters());
  EXPECT_TRUE(anpc_test::derivative_matches(gradient - already, numeric));  // accumulated
  // dL/dinput is the input Jacobian transposed times dL/dO.
  MatrixXd jacobian(2, 8);
  mlp.d_output_d_input(hidden, jacobian);
  EXPECT_MATRIX_NEAR(d_input, jacobian.transpose() * d_loss_d_output, 1e-14);
}

INSTANTIATE_TEST_SUITE_P(DirectConnection, MlpDerivatives, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& param_info) {
                           return param_info.param ? "WithD" : "PaperForm";
                         });

TEST(Mlp, ForwardJacobianAndBackwardAllocateNothing) {
  const Mlp mlp = random_mlp(true);
  const VectorXd input = random_vector(8, 4), d_loss_d_output = random_vector(2, 5);
  VectorXd hidden(11), output(2), d_input(8);
  VectorXd gradient = VectorXd::Zero(mlp.parameter_count());
  MatrixXd jacobian(2, 8);
  long allocations = 0;
  {
    anpc_test::AllocationCounter counter;
    mlp.forward(input, hidden, output);
    mlp.d_output_d_input(hidden, jacobian);
    mlp.backward(input, hidden, d_loss_d_output, d_input, gradient);
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(output.allFinite() && jacobian.allFinite() && gradient.allFinite());
}

}  // namespace
