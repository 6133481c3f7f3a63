// Every analytic derivative of the identifier against central finite differences (the shared
// helper): the pose composition, the step's Jacobians (state, torques, weights), the BPTT
// gradients of the series-parallel and parallel losses, and the forward sensitivities of
// Levenberg-Marquardt.
#include <gtest/gtest.h>

#include <tuple>
#include <utility>

#include "anpc/ident/identifier.hpp"
#include "anpc/ident/rollout.hpp"
#include "anpc/ident/sensitivity.hpp"
#include "anpc/ident/step.hpp"
#include "anpc_test/eigen_assert.hpp"
#include "anpc_test/finite_difference.hpp"
#include "test_models.hpp"

namespace {
using namespace anpc;
using namespace anpc::ident;
using anpc_test::check_jacobian;

// The form, its coordinates and the torque history H (increment form).
using Case = std::tuple<ModelForm, IncrementCoordinates, int>;
class Derivatives : public ::testing::TestWithParam<Case> {
 protected:
  [[nodiscard]] ModelForm form() const { return std::get<0>(GetParam()); }
  [[nodiscard]] IncrementCoordinates coordinates() const { return std::get<1>(GetParam()); }
  [[nodiscard]] int history() const { return std::get<2>(GetParam()); }
  [[nodiscard]] IdentifierModel make_model(unsigned seed, Eigen::Index hidden = 4) const {
    return anpc_test::random_model(form(), coordinates(), seed, hidden, history());
  }
};

TEST_P(Derivatives, PoseCompositionJacobians) {
  const Eigen::Vector3d o(0.07, -0.004, 0.3);
  for (double theta : {0.0, 1.1, -2.7}) {
    Eigen::Matrix<double, 6, 1> x;
    x << 0.4, -0.2, theta, o;
    Eigen::Matrix3d d_pose, d_output;
    (void)next_pose(form(), coordinates(), x.head<3>(), x.tail<3>(), &d_pose, &d_output);
    Eigen::MatrixXd analytic(3, 6);
    analytic << d_pose, d_output;
    EXPECT_TRUE(check_jacobian(
        [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
          return next_pose(form(), coordinates(), v.head<3>(), v.tail<3>());
        },
        x, analytic, 1e-7, 1e-9));
  }
}

TEST_P(Derivatives, IncrementEncodingInvertsTheComposition) {
  const Pose q(0.3, 0.9, 2.0);
  const Eigen::Vector3d o(0.11, 0.003, -0.25);
  const Pose next = next_pose(ModelForm::Increment, coordinates(), q, o);
  EXPECT_LT((encode_increment(coordinates(), q, next) - o).norm(), 1e-14);
}

TEST_P(Derivatives, PredictorStepJacobians) {
  const PostureIdentifier id(make_model(7));
  const int n = id.state_size();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::VectorXd x(n + 2);
    for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = u(rng);
    x.tail<2>() *= 0.2;  // torques [N m]
    Eigen::VectorXd z_next(n);
    Eigen::MatrixXd d_state(n, n), d_tau(n, 2);
    id.step(x.head(n), x.tail<2>(), z_next, &d_state, &d_tau);
    Eigen::MatrixXd analytic(n, n + 2);
    analytic << d_state, d_tau;
    EXPECT_TRUE(check_jacobian(
        [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
          Eigen::VectorXd out(n);
          id.step(v.head(n), v.tail<2>(), out, nullptr, nullptr);
          return out;
        },
        x, analytic, 1e-6, 1e-8));
    // The step without Jacobians gives the same state, and z_next may alias z.
    Eigen::VectorXd z = x.head(n);
    id.step(z, x.tail<2>(), z, nullptr, nullptr);
    EXPECT_EQ(z, z_next);
  }
}

// The step's weight Jacobian dF/dw at fixed z (what the sensitivities of Levenberg-Marquardt
// chain); asking for it changes neither the step nor its other Jacobians.
TEST_P(Derivatives, StepWeightJacobian) {
  const IdentifierModel model = make_model(13);
  const IdentifierStep step(model);
  const Eigen::Index n = step.layout().size, np = model.network.parameter_count();
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::VectorXd z(n);
    for (Eigen::Index i = 0; i < n; ++i) z[i] = u(rng);
    const Torques tau(0.2 * u(rng), 0.2 * u(rng));
    Eigen::VectorXd z_next(n), z_alone(n);
    Eigen::MatrixXd d_state(n, n), d_tau(n, 2), d_weights(n, np), d_state_alone(n, n),
        d_tau_alone(n, 2);
    step.step(z, tau, z_next, {&d_state, &d_tau, &d_weights});
    step.step(z, tau, z_alone, {&d_state_alone, &d_tau_alone, nullptr});
    EXPECT_EQ(z_next, z_alone);
    EXPECT_EQ(d_state, d_state_alone);
    EXPECT_EQ(d_tau, d_tau_alone);
    EXPECT_TRUE(check_jacobian(
        [&](const Eigen::VectorXd& w) -> Eigen::VectorXd {
          IdentifierModel m = model;
          m.network.set_parameters(w);
          const IdentifierStep probe(m);
          Eigen::VectorXd out(n);
          probe.step(z, tau, out);
          return out;
        },
        model.network.parameters(), d_weights, 1e-6, 1e-8));
  }
}

// The named layout is where the step writes the pose, the increment, the torques and the
// context, and what the predictor reports of its state.
TEST_P(Derivatives, TheLayoutNamesWhatTheStepWrites) {
  const IdentifierModel model = make_model(15, 5);
  const PostureIdentifier id(model);
  const StateLayout& l = id.layout();
  EXPECT_EQ(l.hidden, 5);
  EXPECT_EQ(l.size, id.state_size());
  EXPECT_EQ(l.context + l.hidden, l.size);
  Eigen::VectorXd z = Eigen::VectorXd::Constant(l.size, 0.1), z_next(l.size);
  z.segment<3>(StateLayout::kPose) << 0.3, -0.2, 0.7;
  const Torques tau(0.02, -0.01);
  id.step(z, tau, z_next, nullptr, nullptr);
  const Pose pose = z.segment<3>(StateLayout::kPose), next = z_next.segment<3>(StateLayout::kPose);
  if (form() == ModelForm::Increment) {
    const int h = history();
    EXPECT_EQ(l.torque_history, h);
    EXPECT_EQ(l.size, 6 + 2 * h + 5);
    EXPECT_EQ(l.fed_back, l.increment);
    EXPECT_EQ(id.torque_entries(),
              (std::pair<int, int>{static_cast<int>(l.previous_torque), 2 * h}));
    EXPECT_EQ(Torques(z_next.segment<2>(l.previous_torque)), tau);
    // The older torques move down by one sample.
    EXPECT_EQ(Eigen::VectorXd(z_next.segment(l.previous_torque + 2, 2 * (h - 1))),
              Eigen::VectorXd(z.segment(l.previous_torque, 2 * (h - 1))));
    EXPECT_LT((encode_increment(coordinates(), pose, next) -
               Eigen::Vector3d(z_next.segment<3>(l.increment)))
                  .norm(),
              1e-14);
  } else {
    EXPECT_EQ(l.size, 3 + 5);
    EXPECT_EQ(l.increment, -1);
    EXPECT_EQ(l.fed_back, StateLayout::kPose);
    EXPECT_EQ(id.torque_entries().second, 0);
  }
  // The context follows eq. 12 from the one in z.
  Eigen::VectorXd input(model.network.inputs()), hidden(l.hidden), output(3);
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  Eigen::VectorXd previous_tau = Eigen::VectorXd::Zero(2);
  if (l.has_increment()) {
    previous = z.segment<3>(l.increment);
    previous_tau = z.segment(l.previous_torque, 2 * l.torque_history);
  }
  raw_input(form(), tau, pose, previous, previous_tau, input);
  input = (input - model.scaling.input_offset).cwiseQuotient(model.scaling.input_scale);
  model.network.forward_step(input, z.segment(l.context, l.hidden), hidden, output);
  Eigen::VectorXd context(l.hidden);
  model.network.update_context(z.segment(l.context, l.hidden), hidden, context);
  EXPECT_EQ(Eigen::VectorXd(z_next.segment(l.context, l.hidden)), context);
}

// The tangent step (what the controller's horizon uses) against the step Jacobians above, also
// after online adaptation has changed the weights.
TEST_P(Derivatives, PredictorTangentStepIsTheStepJacobianTimesTheDirections) {
  for (const bool adapted : {false, true}) {
    SCOPED_TRACE(adapted ? "after adaptation" : "trained weights");
    AdaptationSettings adaptation;
    adaptation.enabled = adapted;
    // 6 hidden units: the fixed-size paths of the tangent step.
    PostureIdentifier id(make_model(9, adapted ? 6 : 4), adaptation);
    id.reset({0.1, -0.2, 0.4});
    if (adapted) {
      id.observe({0.12, -0.19, 0.45}, {0.02, 0.01});
      id.observe({0.15, -0.17, 0.47}, {0.03, -0.01});
    }
    const int n = id.state_size();
    std::mt19937 rng(12);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    for (const int m : {0, 2, 9}) {
      Eigen::VectorXd z(n);
      id.current_state(z);
      for (Eigen::Index i = 3; i < n; ++i) z[i] += u(rng);
      const Torques tau(0.2 * u(rng), 0.2 * u(rng));
      Eigen::MatrixXd directions(n, m), tangent(n, m), d_state(n, n), d_tau(n, 2),
          d_tau_tangent(n, 2);
      for (Eigen::Index i = 0; i < directions.size(); ++i) directions.data()[i] = u(rng);
      Eigen::VectorXd z_next(n), z_next_tangent(n);
      id.step(z, tau, z_next, &d_state, &d_tau);
      id.step_sensitivity(z, tau, z_next_tangent, directions, tangent, &d_tau_tangent);
      EXPECT_EQ(z_next_tangent, z_next);
      EXPECT_MATRIX_NEAR(d_tau_tangent, d_tau, 1e-13 * (1.0 + d_tau.norm()));
      const Eigen::MatrixXd expected = d_state * directions;
      if (m > 0) {
        EXPECT_MATRIX_NEAR(tangent, expected, 1e-13 * (1.0 + expected.norm())) << "m " << m;
      }
      // The adjoint step is the transpose of the same Jacobians.
      Eigen::VectorXd weights(n), w_state(n);
      for (Eigen::Index i = 0; i < n; ++i) weights[i] = u(rng);
      Torques w_tau;
      ASSERT_TRUE(id.step_adjoint(z, tau, weights, w_state, w_tau));
      const Eigen::VectorXd expected_state = d_state.transpose() * weights;
      const Torques expected_tau = d_tau.transpose() * weights;
      EXPECT_MATRIX_NEAR(w_state, expected_state, 1e-13 * (1.0 + expected_state.norm()));
      EXPECT_MATRIX_NEAR(w_tau, expected_tau, 1e-13 * (1.0 + expected_tau.norm()));
    }
  }
}

TEST_P(Derivatives, BpttGradientsOfBothConfigurations) {
  const IdentifierModel model = make_model(5, 3);
  const PreparedSet set = prepare(anpc_test::small_data(24), form(), coordinates());
  RolloutSettings rs;
  rs.pose_weights = {1.0, 2.0, 0.5};
  rs.parallel_output_weight = 0.3;
  Rollout rollout(model, 24, rs);
  Eigen::VectorXd context = Eigen::VectorXd::Constant(3, 0.2);
  for (const auto c : {Configuration::SeriesParallel, Configuration::Parallel}) {
    Eigen::VectorXd gradient;
    rollout.run(model, set, 4, 16, c, context, &gradient);
    EXPECT_TRUE(check_jacobian(
        [&](const Eigen::VectorXd& w) -> Eigen::VectorXd {
          IdentifierModel m = model;
          m.network.set_parameters(w);
          return Eigen::VectorXd::Constant(1, rollout.run(m, set, 4, 16, c, context));
        },
        model.network.parameters(), gradient.transpose(), 1e-5, 1e-9))
        << (c == Configuration::Parallel ? "parallel" : "series-parallel");
  }
}

TEST_P(Derivatives, SensitivityJacobianOfTheResiduals) {
  const IdentifierModel model = make_model(9, 3);
  const PreparedSet set = prepare(anpc_test::small_data(20), form(), coordinates());
  for (const auto c : {Configuration::SeriesParallel, Configuration::Parallel}) {
    Eigen::VectorXd r;
    Eigen::MatrixXd jacobian;
    residuals(model, set, c, 8, {1.0, 1.0, 4.0}, r, &jacobian);
    EXPECT_TRUE(check_jacobian(
        [&](const Eigen::VectorXd& w) -> Eigen::VectorXd {
          IdentifierModel m = model;
          m.network.set_parameters(w);
          Eigen::VectorXd out;
          residuals(m, set, c, 8, {1.0, 1.0, 4.0}, out, nullptr);
          return out;
        },
        model.network.parameters(), jacobian, 1e-5, 1e-9))
        << (c == Configuration::Parallel ? "parallel" : "series-parallel");
  }
}

TEST(Residuals, SeriesParallelCostIsTheRolloutLoss) {
  const IdentifierModel model =
      anpc_test::random_model(ModelForm::Increment, IncrementCoordinates::Arc, 2, 3);
  const PreparedSet set =
      prepare(anpc_test::small_data(30), ModelForm::Increment, IncrementCoordinates::Arc);
  Rollout rollout(model, 30);
  Eigen::VectorXd r;
  residuals(model, set, Configuration::SeriesParallel, 30, Eigen::Vector3d::Ones(), r, nullptr);
  EXPECT_NEAR(
      0.5 * r.squaredNorm(),
      rollout.run(model, set, 0, 30, Configuration::SeriesParallel, Eigen::VectorXd::Zero(3)),
      1e-12);
}

INSTANTIATE_TEST_SUITE_P(
    Forms, Derivatives,
    ::testing::Values(Case{ModelForm::Paper, IncrementCoordinates::Arc, 1},
                      Case{ModelForm::Increment, IncrementCoordinates::Arc, 1},
                      Case{ModelForm::Increment, IncrementCoordinates::RobotFrame, 1},
                      Case{ModelForm::Increment, IncrementCoordinates::Arc, 2},
                      Case{ModelForm::Increment, IncrementCoordinates::Arc, 3}),
    [](const auto& param_info) {
      return std::string(to_string(std::get<0>(param_info.param))) + "_" +
             std::string(to_string(std::get<1>(param_info.param))) + "_history" +
             std::to_string(std::get<2>(param_info.param));
    });

}  // namespace
