#include "anpc/nn/elman.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "anpc_test/allocation_counter.hpp"
#include "anpc_test/eigen_assert.hpp"
#include "anpc_test/finite_difference.hpp"
#include "random_values.hpp"

namespace {
using anpc::nn::ElmanNetwork;
using anpc::nn::ElmanState;
using anpc::nn::ElmanStepJacobians;
using anpc::nn::ElmanTopology;
using anpc_test::random_vector;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// The 2-2-1 network of the hand computation below.
ElmanNetwork tiny_network() {
  ElmanNetwork net({2, 2, 1, false}, VectorXd{{0.5, 0.25}}, VectorXd{{0.5, 0.75}});
  net.VH() << 0.5, -1.0, 0.25, 2.0;
  net.VC() << 0.1, 0.2, -0.3, 0.4;
  net.Vb() << 0.1, -0.2;
  net.W() << 1.5, -2.0;
  net.Wb() << 0.3;
  return net;
}

// A network with every weight (biases and D included) random, so that no term hides.
ElmanNetwork random_network(bool direct, std::uint64_t seed = 7) {
  ElmanNetwork net({5, 6, 3, direct}, seed);
  net.set_parameters(random_vector(net.parameter_count(), seed + 100, 0.8));
  return net;
}

TEST(ElmanNetwork, ForwardStepMatchesHandComputation) {
  const ElmanNetwork net = tiny_network();
  const VectorXd input{{1.0, 0.5}};
  const VectorXd context{{0.2, -0.4}};
  VectorXd hidden(2), output(1);
  net.forward_step(input, context, hidden, output);
  // net_1 = 0.5*1 - 1*0.5 + 0.1*0.2 + 0.2*(-0.4) + 0.1 = 0.04
  // net_2 = 0.25*1 + 2*0.5 - 0.3*0.2 + 0.4*(-0.4) - 0.2 = 0.83;  h = 2 / (1 + e^-net) - 1
  EXPECT_NEAR(hidden[0], 0.01999733375993107, 1e-15);
  EXPECT_NEAR(hidden[1], 0.39270985964766836, 1e-15);
  EXPECT_NEAR(output[0], 1.5 * 0.01999733375993107 - 2.0 * 0.39270985964766836 + 0.3, 1e-15);
  EXPECT_NEAR(output[0], -0.4554237186554401, 1e-15);
}

// The sizes with a fixed-size forward step (the default 7-6-3, the paper's 5-6-3) and one
// without (4-5-3), with and without D, against eqs. 65, 67, 11 written out.
TEST(ElmanNetwork, ForwardStepIsTheEquationsAtEverySize) {
  for (const Eigen::Index inputs : {7, 5, 4})
    for (const bool direct : {false, true}) {
      SCOPED_TRACE(::testing::Message()
                   << inputs << "-" << (inputs == 4 ? 5 : 6) << "-3" << (direct ? " with D" : ""));
      const Eigen::Index hidden_units = inputs == 4 ? 5 : 6;
      ElmanNetwork net({inputs, hidden_units, 3, direct}, 11);
      net.set_parameters(random_vector(net.parameter_count(), 12, 0.8));
      const VectorXd input = random_vector(inputs, 13, 1.0);
      const VectorXd context = random_vector(hidden_units, 14, 1.0);
      VectorXd hidden(hidden_units), output(3);
      net.forward_step(input, context, hidden, output);
      const VectorXd net_input = net.VH() * input + net.VC() * context + net.Vb();
      const VectorXd h = (0.5 * net_input.array()).tanh().matrix();
      VectorXd o = net.W() * h + net.Wb();
      if (direct) o += net.D() * input;
      EXPECT_MATRIX_NEAR(hidden, h, 1e-15);
      EXPECT_MATRIX_NEAR(output, o, 1e-14);
    }
}

TEST(ElmanNetwork, ContextUpdateIsEquation12) {
  const ElmanNetwork net = tiny_network();
  ElmanState state = net.make_state();
  state.context << 0.2, -0.4;
  VectorXd output(1);
  net.step(state, VectorXd{{1.0, 0.5}}, output);
  // ctx(k+1) = alpha .* ctx(k) + beta .* h(k) with alpha = (0.5, 0.25), beta = (0.5, 0.75).
  EXPECT_NEAR(state.context[0], 0.5 * 0.2 + 0.5 * 0.01999733375993107, 1e-15);
  EXPECT_NEAR(state.context[1], 0.25 * -0.4 + 0.75 * 0.39270985964766836, 1e-15);
  EXPECT_NEAR(state.hidden[1], 0.39270985964766836, 1e-15);
  EXPECT_NEAR(output[0], -0.4554237186554401, 1e-15);

  VectorXd next(2);
  net.update_context(VectorXd{{1.0, 2.0}}, VectorXd{{-1.0, 0.5}}, next);
  EXPECT_MATRIX_NEAR(next, VectorXd({{0.5 - 0.5, 0.5 + 0.375}}), 1e-15);
}

TEST(ElmanNetwork, DefaultIsThePapers56x63) {
  const ElmanNetwork net;
  EXPECT_EQ(net.inputs(), 5);
  EXPECT_EQ(net.hidden(), 6);
  EXPECT_EQ(net.outputs(), 3);
  EXPECT_FALSE(net.topology().direct_input_output);
  EXPECT_EQ(net.parameter_count(), 6 * 5 + 6 * 6 + 6 + 3 * 6 + 3);
  EXPECT_EQ(net.D().size(), 0);
  EXPECT_EQ(ElmanNetwork({5, 6, 3, true}).parameter_count(), 93 + 3 * 5);
}

TEST(ElmanNetwork, SeededInitialisation) {
  const ElmanNetwork a({5, 6, 3, true}, 42), b({5, 6, 3, true}, 42), c({5, 6, 3, true}, 43);
  EXPECT_EQ(a.parameters(), b.parameters());
  EXPECT_EQ(a.alpha(), b.alpha());
  EXPECT_NE(a.parameters(), c.parameters());
  EXPECT_NE(a.beta(), c.beta());
  // Per-unit gains drawn in the open interval (0, 1) of eq. 12, not all equal.
  for (const VectorXd* gain : {&a.alpha(), &a.beta()}) {
    EXPECT_GT(gain->minCoeff(), 0.0);
    EXPECT_LT(gain->maxCoeff(), 1.0);
    EXPECT_GT(gain->maxCoeff() - gain->minCoeff(), 1e-3);
  }
  // Small weights (Glorot bound sqrt(6 / (fan_in + fan_out))), zero biases and D.
  EXPECT_LE(a.VH().cwiseAbs().maxCoeff(), std::sqrt(6.0 / 17.0));
  EXPECT_LE(a.W().cwiseAbs().maxCoeff(), std::sqrt(6.0 / 9.0));
  EXPECT_GT(a.VH().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(a.Vb().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(a.D().cwiseAbs().maxCoeff(), 0.0);
  // Giving the gains keeps the weights of the seed.
  const ElmanNetwork d({5, 6, 3, true}, VectorXd::Constant(6, 0.3), VectorXd::Constant(6, 0.6), 42);
  EXPECT_EQ(d.parameters(), a.parameters());
  EXPECT_EQ(d.alpha(), VectorXd::Constant(6, 0.3));
  EXPECT_EQ(d.beta(), VectorXd::Constant(6, 0.6));
}

TEST(ElmanNetwork, RejectsBadConfiguration) {
  EXPECT_THROW(ElmanNetwork({0, 6, 3}), std::invalid_argument);
  EXPECT_THROW(ElmanNetwork({5, -1, 3}), std::invalid_argument);
  const VectorXd good = VectorXd::Constant(6, 0.5);
  for (double bad : {0.0, 1.0, -0.1, std::numeric_limits<double>::quiet_NaN()}) {
    VectorXd gain = good;
    gain[2] = bad;
    EXPECT_THROW(ElmanNetwork({}, gain, good), std::invalid_argument) << bad;
    EXPECT_THROW(ElmanNetwork({}, good, gain), std::invalid_argument) << bad;
  }
  EXPECT_THROW(ElmanNetwork({}, VectorXd::Constant(5, 0.5), good), std::invalid_argument);
  ElmanNetwork net;
  EXPECT_THROW(net.set_parameters(VectorXd::Zero(92)), std::invalid_argument);
}

TEST(ElmanNetwork, ParameterVectorRoundTripAndLayout) {
  ElmanNetwork net({5, 6, 3, true});
  const VectorXd p = VectorXd::LinSpaced(net.parameter_count(), 0.0,
                                         static_cast<double>(net.parameter_count() - 1));
  net.set_parameters(p);
  EXPECT_EQ(net.parameters(), p);
  // Column-major blocks in the order VH, VC, Vb, W, Wb, D.
  EXPECT_EQ(net.VH()(0, 0), 0.0);
  EXPECT_EQ(net.VH()(1, 0), 1.0);
  EXPECT_EQ(net.VH()(0, 1), 6.0);
  EXPECT_EQ(net.VC()(0, 0), 30.0);
  EXPECT_EQ(net.Vb()[0], 66.0);
  EXPECT_EQ(net.W()(0, 0), 72.0);
  EXPECT_EQ(net.W()(2, 5), 89.0);
  EXPECT_EQ(net.Wb()[2], 92.0);
  EXPECT_EQ(net.D()(0, 0), 93.0);
  EXPECT_EQ(net.D()(2, 4), 107.0);
  // The views write through to the flat vector and back.
  net.W()(1, 2) = -5.0;
  EXPECT_EQ(net.parameters()[net.layout().w + 1 + 2 * 3], -5.0);
  net.mutable_parameters()[net.layout().vb + 3] = 9.5;
  EXPECT_EQ(net.Vb()[3], 9.5);
  // A copy owns its parameters.
  ElmanNetwork copy = net;
  copy.VH()(0, 0) = 123.0;
  EXPECT_EQ(net.VH()(0, 0), 0.0);
  EXPECT_EQ(copy.parameters()[0], 123.0);
}

TEST(ElmanNetwork, SavedStateReplaysThePrediction) {
  const ElmanNetwork net = random_network(false);
  ElmanState state = net.make_state();
  VectorXd output(3);
  for (int k = 0; k < 3; ++k) net.step(state, random_vector(5, 10 + k), output);
  const ElmanState saved = state;
  MatrixXd first(3, 4), second(3, 4);
  for (int n = 0; n < 4; ++n) {
    net.step(state, random_vector(5, 20 + n), output);
    first.col(n) = output;
  }
  state = saved;
  for (int n = 0; n < 4; ++n) {
    net.step(state, random_vector(5, 20 + n), output);
    second.col(n) = output;
  }
  EXPECT_EQ(first, second);
  EXPECT_GT(first.cwiseAbs().maxCoeff(), 0.0);

  state.reset();
  EXPECT_EQ(state.context, VectorXd::Zero(6));
  ElmanState fresh = net.make_state();
  VectorXd fresh_output(3);
  net.step(state, random_vector(5, 30), output);
  net.step(fresh, random_vector(5, 30), fresh_output);
  EXPECT_EQ(output, fresh_output);
}

TEST(ElmanNetwork, ContextCarriesThePast) {
  const ElmanNetwork net = random_network(false);
  ElmanState a = net.make_state(), b = net.make_state();
  VectorXd out_a(3), out_b(3);
  net.step(a, random_vector(5, 1), out_a);
  net.step(b, random_vector(5, 2), out_b);
  net.step(a, random_vector(5, 3), out_a);
  net.step(b, random_vector(5, 3), out_b);
  EXPECT_GT((out_a - out_b).norm(), 1e-6);  // same input now, different history
}

class ElmanDerivatives : public ::testing::TestWithParam<bool> {};

TEST_P(ElmanDerivatives, StepJacobiansMatchFiniteDifferences) {
  const ElmanNetwork net = random_network(GetParam());
  const VectorXd input = random_vector(5, 1);
  const VectorXd context = random_vector(6, 2);
  VectorXd hidden(6), output(3);
  net.forward_step(input, context, hidden, output);

  ElmanStepJacobians jac = net.make_step_jacobians();
  net.step_jacobians(hidden, jac);
  MatrixXd d_output_d_input(3, 5);
  net.d_output_d_input(hidden, d_output_d_input);
  EXPECT_MATRIX_NEAR(d_output_d_input, jac.d_output_d_input, 0.0);

  auto output_of = [&](const VectorXd& g, const VectorXd& c) {
    VectorXd h(6), o(3);
    net.forward_step(g, c, h, o);
    return o;
  };
  auto next_context_of = [&](const VectorXd& g, const VectorXd& c) {
    VectorXd h(6), o(3), next(6);
    net.forward_step(g, c, h, o);
    net.update_context(c, h, next);
    return next;
  };
  EXPECT_TRUE(anpc_test::check_jacobian([&](const VectorXd& g) { return output_of(g, context); },
                                        input, jac.d_output_d_input));
  EXPECT_TRUE(anpc_test::check_jacobian([&](const VectorXd& c) { return output_of(input, c); },
                                        context, jac.d_output_d_context));
  EXPECT_TRUE(
      anpc_test::check_jacobian([&](const VectorXd& g) { return next_context_of(g, context); },
                                input, jac.d_next_context_d_input));
  EXPECT_TRUE(
      anpc_test::check_jacobian([&](const VectorXd& c) { return next_context_of(input, c); },
                                context, jac.d_next_context_d_context));
}

TEST_P(ElmanDerivatives, TorqueColumnsAreEquations69To74) {
  const ElmanNetwork net = random_network(GetParam());
  VectorXd hidden(6), output(3);
  net.forward_step(random_vector(5, 3), random_vector(6, 4), hidden, output);
  MatrixXd jacobian(3, 5);
  net.d_output_d_input(hidden, jacobian);
  // dq_m,k / dtau_i = sum_j W_kj f'(net_j) VH_ji (+ D_ki), for the torque slots i = 0, 1.
  for (int k = 0; k < 3; ++k) {
    for (int i = 0; i < 2; ++i) {
      double expected = GetParam() ? net.D()(k, i) : 0.0;
      for (int j = 0; j < 6; ++j)
        expected += net.W()(k, j) * 0.5 * (1 - hidden[j] * hidden[j]) * net.VH()(j, i);
      EXPECT_NEAR(jacobian(k, i), expected, 1e-15);
    }
  }
}

TEST_P(ElmanDerivatives, BackwardStepMatchesFiniteDifferences) {
  const ElmanNetwork net = random_network(GetParam());
  const VectorXd input = random_vector(5, 5);
  const VectorXd context = random_vector(6, 6);
  const VectorXd d_loss_d_output = random_vector(3, 7);
  const VectorXd d_loss_d_next_context = random_vector(6, 8);
  // L = a . O(k) + b . ctx(k+1): its gradient w.r.t. anything is the VJP with seeds (a, b).
  auto loss_of = [&](const ElmanNetwork& n, const VectorXd& g, const VectorXd& c) {
    VectorXd h(6), o(3), next(6);
    n.forward_step(g, c, h, o);
    n.update_context(c, h, next);
    return d_loss_d_output.dot(o) + d_loss_d_next_context.dot(next);
  };
  VectorXd hidden(6), output(3);
  net.forward_step(input, context, hidden, output);

  VectorXd d_input(5), d_context(6);
  const VectorXd already = VectorXd::Constant(net.parameter_count(), 0.25);
  VectorXd gradient = already;
  net.backward_step(input, context, hidden, d_loss_d_output, d_loss_d_next_context, d_input,
                    d_context, gradient);
  VectorXd d_input_only(5), d_context_only(6);
  net.backward_step(input, context, hidden, d_loss_d_output, d_loss_d_next_context, d_input_only,
                    d_context_only);
  EXPECT_MATRIX_NEAR(d_input_only, d_input, 0.0);
  EXPECT_MATRIX_NEAR(d_context_only, d_context, 0.0);

  EXPECT_TRUE(anpc_test::derivative_matches(
      d_input, anpc_test::central_difference_gradient(
                   [&](const VectorXd& g) { return loss_of(net, g, context); }, input)));
  EXPECT_TRUE(anpc_test::derivative_matches(
      d_context, anpc_test::central_difference_gradient(
                     [&](const VectorXd& c) { return loss_of(net, input, c); }, context)));
  ElmanNetwork probe = net;
  const VectorXd numeric = anpc_test::central_difference_gradient(
      [&](const VectorXd& p) {
        probe.set_parameters(p);
        return loss_of(probe, input, context);
      },
      net.parameters());
  EXPECT_TRUE(anpc_test::derivative_matches(gradient - already, numeric));  // accumulated
}

INSTANTIATE_TEST_SUITE_P(DirectConnection, ElmanDerivatives, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& param_info) {
                           return param_info.param ? "WithD" : "PaperForm";
                         });

TEST(ElmanNetwork, StepsAndDerivativesAllocateNothing) {
  const ElmanNetwork net = random_network(true);
  ElmanState state = net.make_state();
  const ElmanState saved = net.make_state();
  ElmanStepJacobians jac = net.make_step_jacobians();
  const VectorXd input = random_vector(5, 1);
  const VectorXd seed_output = random_vector(3, 2), seed_context = random_vector(6, 3);
  VectorXd output(3), hidden(6), next(6), d_input(5), d_context(6);
  VectorXd gradient = VectorXd::Zero(net.parameter_count());
  MatrixXd jacobian(3, 5);
  MatrixXd outputs(3, 4);  // predictions written into columns of a matrix
  long allocations = 0;
  {
    anpc_test::AllocationCounter counter;
    net.step(state, input, output);
    net.forward_step(input, state.context, hidden, outputs.col(1));
    net.update_context(state.context, hidden, next);
    net.d_output_d_input(state.hidden, jacobian);
    net.step_jacobians(state.hidden, jac);
    net.backward_step(input, saved.context, state.hidden, seed_output, seed_context, d_input,
                      d_context);
    net.backward_step(input, saved.context, state.hidden, seed_output, seed_context, d_input,
                      d_context, gradient);
    state = saved;  // restore
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(output.allFinite() && jacobian.allFinite() && gradient.allFinite());
}

}  // namespace
