// The identifier on the real-time path: observe and step allocate nothing, and the online
// adaptation follows a plant whose mass doubles mid-run.
#include <gtest/gtest.h>

#include "anpc/ident/identifier.hpp"
#include "anpc/ident/training.hpp"
#include "anpc_test/allocation_counter.hpp"
#include "test_models.hpp"

namespace {
using namespace anpc;
using namespace anpc::ident;

IdentifierModel trained_model() {
  TrainingSettings s;
  s.series_parallel.epochs = 8;
  s.parallel.epochs = 4;
  return train(anpc_test::small_data(400, 1), anpc_test::small_data(200, 2), s).model;
}

TEST(Online, ObserveAndStepAllocateNothing) {
  for (const auto form : {ModelForm::Paper, ModelForm::Increment})
    for (const auto method : {AdaptationSettings::Method::Gradient,
                              AdaptationSettings::Method::RecursiveLeastSquares}) {
      AdaptationSettings adapt;
      adapt.enabled = true;
      adapt.method = method;
      PostureIdentifier id(anpc_test::random_model(form, IncrementCoordinates::Arc, 3), adapt);
      const int n = id.state_size();
      Eigen::VectorXd z(n), z_next(n);
      Eigen::MatrixXd d_state(n, n), d_tau(n, 2);
      id.reset({0.1, 0.2, 0.3});
      long allocations = 0;
      {
        anpc_test::AllocationCounter counter;
        for (int k = 0; k < 20; ++k) {
          id.current_state(z);
          id.step(z, {0.01, 0.02}, z_next, &d_state, &d_tau);
          id.step(z_next, {0.01, 0.02}, z_next, nullptr, nullptr);
          id.observe({0.1 + 0.01 * k, 0.2, 0.3 + 0.001 * k}, {0.01, 0.02});
        }
        allocations = counter.count();
      }
      EXPECT_EQ(allocations, 0) << to_string(form);
      EXPECT_EQ(id.last_status(), Status::Ok);
    }
}

TEST(Online, ALostMeasurementIsOneParallelStep) {
  PostureIdentifier id(anpc_test::random_model(ModelForm::Increment, IncrementCoordinates::Arc, 4));
  id.reset({0.0, 0.0, 0.0});
  id.observe({0.01, 0.002, 0.01}, {0.01, 0.02});
  const int n = id.state_size();
  Eigen::VectorXd before(n), after(n), predicted(n);
  id.current_state(before);
  const Torques tau(0.02, 0.01);
  id.step(before, tau, predicted, nullptr, nullptr);
  id.observe({std::nan(""), 0.0, 0.0}, tau);
  id.current_state(after);
  EXPECT_EQ(id.last_status(), Status::InvalidInput);
  EXPECT_EQ(after, predicted);
  // Non-finite torques: nothing to step with, the state stays.
  id.observe({0.0, 0.0, 0.0}, {std::nan(""), 0.0});
  id.current_state(before);
  EXPECT_EQ(id.last_status(), Status::InvalidInput);
  EXPECT_EQ(before, after);
}

// Mean one-step squared pose error over samples [from, to) of a run through `data`.
std::vector<double> one_step_errors(PostureIdentifier& id, const IdentificationData& data) {
  std::vector<double> e;
  id.reset(data.measured[0]);
  for (int k = 0; k < data.samples(); ++k) {
    id.observe(data.measured[static_cast<std::size_t>(k + 1)],
               data.torque[static_cast<std::size_t>(k)]);
    e.push_back(id.last_prediction_error());
  }
  return e;
}
double mean(const std::vector<double>& v, int from, int to) {
  double s = 0.0;
  for (int k = from; k < to; ++k) s += v[static_cast<std::size_t>(k)];
  return s / (to - from);
}

TEST(Online, AdaptationFollowsAPlantWhoseMassDoubles) {
  const IdentifierModel model = trained_model();
  DataSettings s;
  s.samples = 700;
  s.seed = 9;
  plant::Parameters heavy;
  heavy.mass_kg *= 2.0;
  s.robot.events.push_back({100.0, heavy});  // from sample 200 on
  const IdentificationData data = generate_data(s);

  PostureIdentifier fixed(model);
  AdaptationSettings adapt;
  adapt.enabled = true;
  PostureIdentifier adaptive(model, adapt);
  adapt.method = AdaptationSettings::Method::Gradient;
  PostureIdentifier gradient(model, adapt);
  const std::vector<double> e_fixed = one_step_errors(fixed, data);
  const std::vector<double> e_adaptive = one_step_errors(adaptive, data);
  const std::vector<double> e_gradient = one_step_errors(gradient, data);

  const double before = mean(e_fixed, 100, 200);
  const double after_fixed = mean(e_fixed, 600, 700);
  const double after_adaptive = mean(e_adaptive, 600, 700);
  // The change makes the fixed model much worse; adaptation brings the error back down.
  EXPECT_GT(after_fixed, 10.0 * before);
  EXPECT_LT(after_adaptive, 0.2 * after_fixed)
      << "before " << before << " fixed " << after_fixed << " adaptive " << after_adaptive;
  // The paper's plain gradient step stays finite and no worse than no adaptation (it is slow:
  // docs/identification.md).
  EXPECT_LT(mean(e_gradient, 600, 700), 1.5 * after_fixed);
  // And adaptation does not hurt while the plant is unchanged.
  EXPECT_LT(mean(e_adaptive, 100, 200), 3.0 * before);
}

}  // namespace
