#include "anpc/nn/elman_sequence.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

#include "anpc_test/allocation_counter.hpp"
#include "anpc_test/eigen_assert.hpp"
#include "anpc_test/finite_difference.hpp"
#include "random_values.hpp"

namespace {
using anpc::Status;
using anpc::nn::ElmanNetwork;
using anpc::nn::ElmanSequence;
using anpc::nn::ElmanState;
using anpc::nn::ElmanTopology;
using anpc::nn::OutputFeedback;
using anpc::nn::SequenceResult;
using anpc::nn::SequenceSettings;
using anpc_test::random_matrix;
using anpc_test::random_vector;
using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr Eigen::Index kSteps = 12;

ElmanNetwork random_network(bool direct, std::uint64_t seed = 3) {
  ElmanNetwork net({5, 6, 3, direct}, seed);
  net.set_parameters(random_vector(net.parameter_count(), seed + 50, 0.7));
  return net;
}

// The identifier's parallel configuration in scaled coordinates: pose slots 2, 3, 4 are the
// previous outputs 0, 1, 2 through input = scale * output + offset.
SequenceSettings parallel_settings() {
  return SequenceSettings::parallel({{2, 0, 1.5, 0.1}, {3, 1, 0.8, -0.2}, {4, 2, 1.2, 0.05}});
}

// The loss by hand, with ElmanNetwork::step and the feedback applied in the loop.
double reference_loss(const ElmanNetwork& net, const SequenceSettings& settings,
                      const MatrixXd& inputs, const MatrixXd& targets, const VectorXd& context,
                      MatrixXd* outputs = nullptr) {
  ElmanState state = net.make_state();
  state.context = context;
  VectorXd weights =
      settings.output_weights.size() ? settings.output_weights : VectorXd::Ones(net.outputs());
  VectorXd output(net.outputs()), previous(net.outputs());
  double loss = 0.0;
  for (Eigen::Index k = 0; k < inputs.cols(); ++k) {
    VectorXd g = inputs.col(k);
    if (k > 0) {
      for (const OutputFeedback& f : settings.feedback)
        g[f.input] = f.scale * previous[f.output] + f.offset;
    }
    net.step(state, g, output);
    if (outputs != nullptr) outputs->col(k) = output;
    loss += 0.5 * (weights.array() * (output - targets.col(k)).array().square()).sum();
    previous = output;
  }
  return loss;
}

struct Case {
  const char* name;
  bool direct;
  SequenceSettings settings;
  bool zero_context;
};

class SequenceGradient : public ::testing::TestWithParam<int> {
 public:
  static Case make_case(int which) {
    switch (which) {
      case 0:
        return {"SeriesParallel", false, SequenceSettings::series_parallel(), true};
      case 1:
        return {"Parallel", false, parallel_settings(), true};
      case 2: {
        SequenceSettings s = parallel_settings();
        s.output_weights = VectorXd{{2.0, 0.5, 3.0}};
        return {"ParallelWeightedWithDAndContext", true, s, false};
      }
      default: {
        SequenceSettings s;
        s.output_weights = VectorXd{{1.0, 0.0, 4.0}};
        return {"SeriesParallelWeightedWithD", true, s, false};
      }
    }
  }
};

TEST_P(SequenceGradient, LossMatchesAHandLoop) {
  const Case c = make_case(GetParam());
  const ElmanNetwork net = random_network(c.direct);
  const MatrixXd inputs = random_matrix(5, kSteps, 11);
  const MatrixXd targets = random_matrix(3, kSteps, 12);
  const VectorXd context = c.zero_context ? VectorXd::Zero(6) : random_vector(6, 13, 0.5);
  ElmanSequence sequence(net.topology(), c.settings, kSteps);
  const SequenceResult result = sequence.loss(net, inputs, targets, context);
  ASSERT_EQ(result.status, Status::Ok);
  MatrixXd outputs(3, kSteps);
  EXPECT_NEAR(result.loss, reference_loss(net, c.settings, inputs, targets, context, &outputs),
              1e-12);
  EXPECT_MATRIX_NEAR(sequence.outputs(), outputs, 1e-14);
  EXPECT_EQ(sequence.steps(), kSteps);
  // Fed-back slots hold the map of the previous outputs; the others hold the data.
  for (const OutputFeedback& f : c.settings.feedback) {
    EXPECT_EQ(sequence.used_inputs()(f.input, 0), inputs(f.input, 0));
    for (Eigen::Index k = 1; k < kSteps; ++k)
      EXPECT_NEAR(sequence.used_inputs()(f.input, k), f.scale * outputs(f.output, k - 1) + f.offset,
                  1e-14);
  }
  EXPECT_EQ(sequence.used_inputs().row(0), inputs.row(0));
}

TEST_P(SequenceGradient, GradientMatchesFiniteDifferences) {
  const Case c = make_case(GetParam());
  const ElmanNetwork net = random_network(c.direct);
  const MatrixXd inputs = random_matrix(5, kSteps, 21);
  const MatrixXd targets = random_matrix(3, kSteps, 22);
  const VectorXd context = c.zero_context ? VectorXd::Zero(6) : random_vector(6, 23, 0.5);
  ElmanSequence sequence(net.topology(), c.settings, kSteps);
  VectorXd gradient(net.parameter_count());
  const SequenceResult result = sequence.loss_and_gradient(net, inputs, targets, context, gradient);
  ASSERT_EQ(result.status, Status::Ok);
  const VectorXd d_initial_context = sequence.d_loss_d_initial_context();

  ElmanNetwork probe = net;
  ElmanSequence probe_sequence(net.topology(), c.settings, kSteps);
  const VectorXd numeric = anpc_test::central_difference_gradient(
      [&](const VectorXd& p) {
        probe.set_parameters(p);
        return probe_sequence.loss(probe, inputs, targets, context).loss;
      },
      net.parameters());
  EXPECT_TRUE(anpc_test::derivative_matches(gradient, numeric));
  EXPECT_GT(gradient.norm(), 1e-3);

  const VectorXd numeric_context = anpc_test::central_difference_gradient(
      [&](const VectorXd& ctx) { return probe_sequence.loss(net, inputs, targets, ctx).loss; },
      context);
  EXPECT_TRUE(anpc_test::derivative_matches(d_initial_context, numeric_context));
}

INSTANTIATE_TEST_SUITE_P(Configurations, SequenceGradient, ::testing::Range(0, 4),
                         [](const ::testing::TestParamInfo<int>& param_info) {
                           return std::string(SequenceGradient::make_case(param_info.param).name);
                         });

// In the parallel configuration the gradient also runs through the fed-back outputs: it differs
// from the series-parallel gradient on the very same inputs (the used ones).
TEST(ElmanSequence, ParallelGradientFlowsThroughTheFedBackOutputs) {
  const ElmanNetwork net = random_network(false);
  const MatrixXd inputs = random_matrix(5, kSteps, 31);
  const MatrixXd targets = random_matrix(3, kSteps, 32);
  const VectorXd context = VectorXd::Zero(6);
  ElmanSequence parallel(net.topology(), parallel_settings(), kSteps);
  ElmanSequence series(net.topology(), SequenceSettings::series_parallel(), kSteps);
  VectorXd g_parallel(net.parameter_count()), g_series(net.parameter_count());
  const double loss_parallel =
      parallel.loss_and_gradient(net, inputs, targets, context, g_parallel).loss;
  const MatrixXd used = parallel.used_inputs();
  const double loss_series = series.loss_and_gradient(net, used, targets, context, g_series).loss;
  EXPECT_NEAR(loss_parallel, loss_series, 1e-12);  // same forward pass
  EXPECT_GT((g_parallel - g_series).norm(), 1e-3 * g_parallel.norm());
}

TEST(ElmanSequence, WorkspaceServesShorterSequences) {
  const ElmanNetwork net = random_network(true);
  const MatrixXd inputs = random_matrix(5, 7, 41);
  const MatrixXd targets = random_matrix(3, 7, 42);
  const VectorXd context = random_vector(6, 43);
  ElmanSequence roomy(net.topology(), parallel_settings(), 50);
  ElmanSequence exact(net.topology(), parallel_settings(), 7);
  VectorXd g_roomy(net.parameter_count()), g_exact(net.parameter_count());
  // A longer run first, so that stale workspace columns would show.
  VectorXd scratch(net.parameter_count());
  (void)roomy.loss_and_gradient(net, random_matrix(5, 50, 44), random_matrix(3, 50, 45), context,
                                scratch);
  const SequenceResult a = roomy.loss_and_gradient(net, inputs, targets, context, g_roomy);
  const SequenceResult b = exact.loss_and_gradient(net, inputs, targets, context, g_exact);
  EXPECT_EQ(a.loss, b.loss);
  EXPECT_MATRIX_NEAR(g_roomy, g_exact, 1e-15);
  EXPECT_EQ(roomy.steps(), 7);
  EXPECT_EQ(roomy.outputs().cols(), 7);
  EXPECT_EQ(roomy.contexts().cols(), 8);
}

TEST(ElmanSequence, BadSizesAndNonFiniteReportAStatus) {
  const ElmanNetwork net = random_network(false);
  ElmanSequence sequence(net.topology(), SequenceSettings::series_parallel(), 5);
  const MatrixXd inputs = random_matrix(5, 5, 1), targets = random_matrix(3, 5, 2);
  const VectorXd context = VectorXd::Zero(6);
  VectorXd gradient(net.parameter_count());
  EXPECT_EQ(sequence.loss(net, random_matrix(5, 6, 1), random_matrix(3, 6, 2), context).status,
            Status::InvalidInput);  // longer than the workspace
  EXPECT_EQ(sequence.loss(net, inputs, random_matrix(3, 4, 2), context).status,
            Status::InvalidInput);
  EXPECT_EQ(sequence.loss(net, inputs, targets, VectorXd::Zero(5)).status, Status::InvalidInput);
  EXPECT_EQ(sequence.loss(random_network(true), inputs, targets, context).status,
            Status::InvalidInput);  // another topology
  VectorXd short_gradient(10);
  EXPECT_EQ(sequence.loss_and_gradient(net, inputs, targets, context, short_gradient).status,
            Status::InvalidInput);
  MatrixXd bad_targets = targets;
  bad_targets(1, 3) = std::numeric_limits<double>::quiet_NaN();
  const SequenceResult r = sequence.loss_and_gradient(net, inputs, bad_targets, context, gradient);
  EXPECT_EQ(r.status, Status::NonFinite);
  EXPECT_TRUE(gradient.allFinite());
  EXPECT_EQ(sequence.loss(net, inputs, targets, context).status, Status::Ok);
}

TEST(ElmanSequence, RejectsBadSettings) {
  const ElmanTopology topology;
  EXPECT_THROW(ElmanSequence(topology, SequenceSettings::parallel({{5, 0}}), 10),
               std::invalid_argument);
  EXPECT_THROW(ElmanSequence(topology, SequenceSettings::parallel({{2, 3}}), 10),
               std::invalid_argument);
  EXPECT_THROW(ElmanSequence(topology, SequenceSettings::parallel({{2, 0}, {2, 1}}), 10),
               std::invalid_argument);
  EXPECT_THROW(
      ElmanSequence(
          topology,
          SequenceSettings::parallel({{2, 0, std::numeric_limits<double>::infinity(), 0.0}}), 10),
      std::invalid_argument);
  SequenceSettings weights;
  weights.output_weights = VectorXd{{1.0, 2.0}};
  EXPECT_THROW(ElmanSequence(topology, weights, 10), std::invalid_argument);
  weights.output_weights = VectorXd{{1.0, -2.0, 1.0}};
  EXPECT_THROW(ElmanSequence(topology, weights, 10), std::invalid_argument);
  EXPECT_THROW(ElmanSequence(topology, {}, 0), std::invalid_argument);
  EXPECT_NO_THROW(ElmanSequence(topology, parallel_settings(), 1));
}

TEST(ElmanSequence, RepeatedTrainingCallsAllocateNothing) {
  const ElmanNetwork net = random_network(true);
  const Eigen::Index steps = 200;
  const MatrixXd inputs = random_matrix(5, steps, 51);
  const MatrixXd targets = random_matrix(3, steps, 52);
  const VectorXd context = VectorXd::Zero(6);
  ElmanSequence sequence(net.topology(), parallel_settings(), steps);
  VectorXd gradient(net.parameter_count());
  long allocations = 0;
  SequenceResult a, b;
  {
    anpc_test::AllocationCounter counter;
    a = sequence.loss_and_gradient(net, inputs, targets, context, gradient);
    b = sequence.loss(net, inputs.leftCols(150), targets.leftCols(150), context);
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(a.status, Status::Ok);
  EXPECT_EQ(b.status, Status::Ok);
}

}  // namespace
