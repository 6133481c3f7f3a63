// The training rollout steps as the predictor does: its parallel run is the identifier running
// free from the measured state, its series-parallel run the identifier corrected by every
// measurement, bit for bit. Its workspace serves shorter runs, and a run with its gradient
// allocates nothing. (The gradient itself: derivatives_test.cpp.)
#include <gtest/gtest.h>

#include <stdexcept>

#include "anpc/ident/identifier.hpp"
#include "anpc/ident/rollout.hpp"
#include "anpc_test/allocation_counter.hpp"
#include "test_models.hpp"

namespace {
using namespace anpc;
using namespace anpc::ident;

class RolloutForms : public ::testing::TestWithParam<ModelForm> {};

// A random model in arc coordinates, a prepared set of `samples` and a zero initial context.
struct Case {
  Case(ModelForm form, unsigned seed, int samples)
      : model(anpc_test::random_model(form, IncrementCoordinates::Arc, seed)),
        set(prepare(anpc_test::small_data(samples), model.form, model.coordinates)),
        context(Eigen::VectorXd::Zero(model.network.hidden())) {}
  IdentifierModel model;
  PreparedSet set;
  Eigen::VectorXd context;
};

TEST_P(RolloutForms, ParallelRunIsTheIdentifierRunningFree) {
  const IdentifierModel model = anpc_test::random_model(GetParam(), IncrementCoordinates::Arc, 4);
  const PreparedSet set = prepare(anpc_test::small_data(20), model.form, model.coordinates);
  const Eigen::Index begin = 5, steps = 12;
  const Eigen::VectorXd context = Eigen::VectorXd::Constant(model.network.hidden(), 0.1);
  Rollout rollout(model, steps);
  (void)rollout.run(model, set, begin, steps, Configuration::Parallel, context);

  const PostureIdentifier id(model);
  const StateLayout& l = id.layout();
  Eigen::VectorXd z = Eigen::VectorXd::Zero(l.size);
  z.segment<3>(StateLayout::kPose) = set.pose.col(begin);
  if (l.has_increment()) {
    z.segment<3>(l.increment) = set.increment.col(begin - 1);
    z.segment<2>(l.previous_torque) = set.torque.col(begin - 1);
  }
  z.segment(l.context, l.hidden) = context;
  for (Eigen::Index i = 0; i < steps; ++i) {
    id.step(z, set.torque.col(begin + i), z, nullptr, nullptr);
    EXPECT_EQ(Pose(z.segment<3>(StateLayout::kPose)), Pose(rollout.predicted_poses().col(i)))
        << "step " << i;
  }
}

TEST_P(RolloutForms, SeriesParallelRunIsTheIdentifierCorrectedByTheMeasurement) {
  const IdentifierModel model = anpc_test::random_model(GetParam(), IncrementCoordinates::Arc, 6);
  const PreparedSet set = prepare(anpc_test::small_data(15), model.form, model.coordinates);
  Rollout rollout(model, set.samples());
  (void)rollout.run(model, set, 0, set.samples(), Configuration::SeriesParallel,
                    Eigen::VectorXd::Zero(model.network.hidden()));
  PostureIdentifier id(model);  // adaptation off
  id.reset(set.pose.col(0));
  for (Eigen::Index k = 0; k < set.samples(); ++k) {
    id.observe(set.pose.col(k + 1), set.torque.col(k));
    EXPECT_EQ(id.last_prediction(), Pose(rollout.predicted_poses().col(k))) << "step " << k;
  }
}

INSTANTIATE_TEST_SUITE_P(Forms, RolloutForms,
                         ::testing::Values(ModelForm::Paper, ModelForm::Increment),
                         [](const auto& param_info) {
                           return std::string(to_string(param_info.param));
                         });

TEST(Rollout, WorkspaceServesShorterRuns) {
  const IdentifierModel model =
      anpc_test::random_model(ModelForm::Increment, IncrementCoordinates::Arc, 8);
  const PreparedSet set = prepare(anpc_test::small_data(40), model.form, model.coordinates);
  const Eigen::VectorXd context = Eigen::VectorXd::Constant(model.network.hidden(), -0.2);
  Rollout roomy(model, 40), exact(model, 7);
  Eigen::VectorXd g_roomy, g_exact, scratch;
  for (const auto c : {Configuration::SeriesParallel, Configuration::Parallel}) {
    // A longer run first, so that stale workspace columns would show.
    (void)roomy.run(model, set, 0, 40, c, context, &scratch);
    const double a = roomy.run(model, set, 10, 7, c, context, &g_roomy);
    const double b = exact.run(model, set, 10, 7, c, context, &g_exact);
    EXPECT_EQ(a, b);
    EXPECT_EQ(g_roomy, g_exact);
    EXPECT_EQ(roomy.predicted_poses().cols(), 7);
    EXPECT_EQ(Eigen::MatrixXd(roomy.predicted_poses()), Eigen::MatrixXd(exact.predicted_poses()));
  }
}

TEST(Rollout, RejectsRunsOutsideTheSetOrTheWorkspace) {
  const Case c(ModelForm::Paper, 9, 10);
  const auto& [model, set, context] = c;
  Rollout rollout(model, 6);
  const auto run = [&](Eigen::Index begin, Eigen::Index steps) {
    return rollout.run(model, set, begin, steps, Configuration::Parallel, context);
  };
  EXPECT_THROW(run(0, 7), std::invalid_argument);   // longer than the workspace
  EXPECT_THROW(run(6, 6), std::invalid_argument);   // past the end of the set
  EXPECT_THROW(run(-1, 3), std::invalid_argument);  // before its start
  EXPECT_THROW(run(0, 0), std::invalid_argument);
  EXPECT_NO_THROW(run(4, 6));
  EXPECT_THROW(Rollout(model, 0), std::invalid_argument);
}

TEST(Rollout, RepeatedRunsWithTheirGradientAllocateNothing) {
  const Case c(ModelForm::Increment, 10, 200);
  const auto& [model, set, context] = c;
  Rollout rollout(model, 200);
  Eigen::VectorXd gradient(model.network.parameter_count());
  long allocations = 0;
  double parallel = 0.0, series_parallel = 0.0;
  {
    anpc_test::AllocationCounter counter;
    parallel = rollout.run(model, set, 0, 200, Configuration::Parallel, context, &gradient);
    series_parallel =
        rollout.run(model, set, 20, 150, Configuration::SeriesParallel, context, &gradient);
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(parallel, 0.0);
  EXPECT_GT(series_parallel, 0.0);
  EXPECT_TRUE(gradient.allFinite());
}

}  // namespace
