// Offline training: every optimiser lowers the loss on a toy linear system that the network
// (with its direct connection) can represent, Levenberg-Marquardt fits it exactly, and training
// is deterministic in its seed.
#include <gtest/gtest.h>

#include "anpc/ident/rollout.hpp"
#include "anpc/ident/training.hpp"

namespace {
using namespace anpc;
using namespace anpc::ident;

// o(k) = A o(k-1) + B tau(k) + C tau(k-1) in robot-frame increments, the poses composed from them.
IdentificationData toy_linear_system(int samples, unsigned seed) {
  Eigen::Matrix3d a;
  a << 0.6, 0.1, 0.0, -0.1, 0.5, 0.0, 0.0, 0.0, 0.7;
  Eigen::Matrix<double, 3, 2> b, c;
  b << 1.0, 1.0, 0.2, -0.2, -0.5, 0.5;
  c << 0.5, 0.5, 0.0, 0.1, -0.2, 0.2;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  IdentificationData d;
  d.sample_time_s = 0.5;
  Pose q(0.0, 0.0, 0.0);
  Eigen::Vector3d o = Eigen::Vector3d::Zero();
  Torques tau_prev = Torques::Zero();
  for (int k = 0; k <= samples; ++k) {
    d.time_s.push_back(0.5 * k);
    d.measured.push_back(q);
    d.state.push_back({q.x(), q.y(), q.z(), 0.0, 0.0});
    if (k == samples) break;
    const Torques tau(u(rng), u(rng));
    o = a * o + b * tau + c * tau_prev;
    q = next_pose(ModelForm::Increment, IncrementCoordinates::RobotFrame, q, o);
    d.torque.push_back(tau);
    d.excitation.push_back(tau);
    tau_prev = tau;
  }
  return d;
}

TrainingSettings toy_settings(Optimizer optimizer) {
  TrainingSettings s;
  s.coordinates = IncrementCoordinates::RobotFrame;
  s.hidden = 3;
  s.optimizer = optimizer;
  s.least_squares_initialisation = false;
  s.parallel_window = 20;
  if (optimizer == Optimizer::GradientDescent) {
    s.series_parallel = {300, 0.1, 0.1, 0, 50};
    s.parallel = {50, 0.01, 0.01, 0, 25};
  } else if (optimizer == Optimizer::Adam) {
    s.series_parallel = {300, 1e-2, 1e-3, 0, 50};
    s.parallel = {50, 1e-3, 1e-4, 0, 25};
  } else {
    s.series_parallel = {15, 1e-3, 1e-3, 0, 5};
    s.parallel = {5, 1e-3, 1e-3, 0, 5};
  }
  return s;
}

double loss_of(const IdentifierModel& m, const IdentificationData& d, Configuration c) {
  const PreparedSet set = prepare(d, m.form, m.coordinates);
  Rollout rollout(m, set.samples());
  return rollout.run(m, set, 0, set.samples(), c, Eigen::VectorXd::Zero(m.network.hidden()));
}

class Optimisers : public ::testing::TestWithParam<Optimizer> {};

TEST_P(Optimisers, LowerTheLossOnALinearSystem) {
  const IdentificationData training = toy_linear_system(120, 1);
  const IdentificationData validation = toy_linear_system(60, 2);
  const TrainingSettings s = toy_settings(GetParam());
  IdentifierModel start = IdentifierModel::untrained(s.form, s.coordinates, s.hidden,
                                                     s.direct_input_output, 0.5, s.seed);
  start.scaling = fit_scaling(prepare(training, s.form, s.coordinates), s.form);
  int calls = 0;
  const TrainingResult r = train(training, validation, s, [&](const TrainingProgress& p) {
    ++calls;
    EXPECT_LE(p.epoch, p.epochs);
  });
  EXPECT_GT(calls, 0);
  for (const auto c : {Configuration::SeriesParallel, Configuration::Parallel}) {
    const double before = loss_of(start, training, c);
    const double after = loss_of(r.model, training, c);
    EXPECT_LT(after, 0.5 * before) << to_string(GetParam());
    EXPECT_LT(loss_of(r.model, validation, c), loss_of(start, validation, c));
  }
  if (GetParam() == Optimizer::LevenbergMarquardt) {
    EXPECT_LT(loss_of(r.model, training, Configuration::SeriesParallel), 1e-8);
  }
  EXPECT_EQ(r.model.training.optimizer, to_string(GetParam()));
  EXPECT_EQ(r.model.training.training_samples, 120);
}

INSTANTIATE_TEST_SUITE_P(All, Optimisers,
                         ::testing::Values(Optimizer::GradientDescent, Optimizer::Adam,
                                           Optimizer::LevenbergMarquardt),
                         [](const auto& param_info) {
                           return std::string(to_string(param_info.param));
                         });

TEST(Training, LeastSquaresStartFitsTheLinearSystemAlready) {
  TrainingSettings s = toy_settings(Optimizer::LevenbergMarquardt);
  s.least_squares_initialisation = true;
  s.series_parallel.epochs = 0;
  s.parallel.epochs = 0;
  const IdentificationData training = toy_linear_system(120, 1);
  const TrainingResult r = train(training, toy_linear_system(60, 2), s);
  EXPECT_LT(loss_of(r.model, training, Configuration::SeriesParallel), 1e-12);
}

TEST(Training, IsDeterministicInItsSeed) {
  const IdentificationData training = toy_linear_system(80, 3);
  const IdentificationData validation = toy_linear_system(40, 4);
  for (const auto optimizer : {Optimizer::Adam, Optimizer::LevenbergMarquardt}) {
    TrainingSettings s = toy_settings(optimizer);
    s.series_parallel.epochs = optimizer == Optimizer::Adam ? 50 : 5;
    s.parallel.epochs = optimizer == Optimizer::Adam ? 20 : 3;
    const TrainingResult a = train(training, validation, s);
    const TrainingResult b = train(training, validation, s);
    EXPECT_EQ(a.model.network.parameters(), b.model.network.parameters());
    EXPECT_EQ(a.model.network.alpha(), b.model.network.alpha());
    s.seed = 2;
    const TrainingResult c = train(training, validation, s);
    EXPECT_NE(a.model.network.parameters(), c.model.network.parameters());
  }
}

TEST(Training, EarlyStoppingEndsAPhase) {
  TrainingSettings s = toy_settings(Optimizer::Adam);
  s.series_parallel = {5000, 1e-2, 1e-2, 2, 10};
  s.parallel.epochs = 0;
  const TrainingResult r = train(toy_linear_system(60, 5), toy_linear_system(30, 6), s);
  EXPECT_LT(r.series_parallel_epochs, 5000);
}

TEST(Training, RejectsBadSettings) {
  TrainingSettings s;
  s.hidden = 0;
  EXPECT_THROW(s.validate(), std::invalid_argument);
  s = TrainingSettings{};
  s.series_parallel.learning_rate = -1.0;
  EXPECT_THROW(s.validate(), std::invalid_argument);
  s = TrainingSettings{};
  s.gradient_clip = 0.0;
  EXPECT_THROW(s.validate(), std::invalid_argument);
}

}  // namespace
