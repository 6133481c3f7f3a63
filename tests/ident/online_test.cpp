// The identifier on the real-time path: observe and step allocate nothing, the online
// adaptation follows a plant whose mass doubles mid-run, and its dead zone holds the weights
// until then.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <tuple>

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

// 700 samples of a robot whose mass doubles at t = 100 s, from sample 200 on.
IdentificationData mass_doubling_data() {
  DataSettings s;
  s.samples = 700;
  s.seed = 9;
  plant::Parameters heavy;
  heavy.mass_kg *= 2.0;
  s.robot.events.push_back({100.0, heavy});
  return generate_data(s);
}

TEST(Online, AdaptationFollowsAPlantWhoseMassDoubles) {
  const IdentifierModel model = trained_model();
  const IdentificationData data = mass_doubling_data();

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

// The dead zone: its statistic is the smoothed one-step position error; below it the weights
// stay the offline ones (every prediction equals the fixed model's, bit for bit), above it the
// adaptation runs and follows the change.
TEST(Online, TheDeadZoneHoldsTheWeightsUntilThePlantChanges) {
  const IdentifierModel model = trained_model();
  const IdentificationData data = mass_doubling_data();
  constexpr int kChange = 200;

  PostureIdentifier fixed(model);
  const std::vector<double> e_fixed = one_step_errors(fixed, data);

  // A zone no error reaches: nothing adapts, and the statistic is the recurrence of its doc.
  AdaptationSettings adapt;
  adapt.enabled = true;
  adapt.dead_zone_m = 1.0;
  adapt.gate_window = 4.0;
  PostureIdentifier closed(model, adapt);
  closed.reset(data.measured[0]);
  std::vector<double> gate(data.samples());
  double mean_square = 0.0;
  for (int k = 0; k < data.samples(); ++k) {
    const Pose& measured = data.measured[static_cast<std::size_t>(k + 1)];
    closed.observe(measured, data.torque[static_cast<std::size_t>(k)]);
    ASSERT_EQ(closed.last_prediction_error(), e_fixed[static_cast<std::size_t>(k)]) << k;
    const double square = (measured - closed.last_prediction()).head<2>().squaredNorm();
    mean_square += (square - mean_square) / adapt.gate_window;
    ASSERT_NEAR(closed.gate_error_m(), std::sqrt(mean_square), 1e-15) << k;
    gate[static_cast<std::size_t>(k)] = closed.gate_error_m();
  }
  EXPECT_EQ(closed.adaptation_updates(), 0);

  // The sensor's noise widens the zone the same way.
  adapt.dead_zone_m = 0.0;
  adapt.position_noise_std_m = 1.0;
  PostureIdentifier noisy(model, adapt);
  EXPECT_EQ(one_step_errors(noisy, data), e_fixed);
  EXPECT_EQ(noisy.adaptation_updates(), 0);

  // A zone between the error before the change and after it.
  const double before = *std::max_element(gate.begin(), gate.begin() + kChange);
  const double after = *std::min_element(gate.begin() + kChange + 20, gate.end());
  ASSERT_LT(2.0 * before, after);
  adapt.position_noise_std_m = 0.0;
  adapt.dead_zone_m = 1.5 * before;
  PostureIdentifier gated(model, adapt);
  const std::vector<double> e_gated = one_step_errors(gated, data);
  for (int k = 0; k < kChange; ++k) {
    ASSERT_EQ(e_gated[static_cast<std::size_t>(k)], e_fixed[static_cast<std::size_t>(k)]) << k;
  }
  EXPECT_GT(gated.adaptation_updates(), 0);
  EXPECT_LT(gated.adaptation_updates(), data.samples() - kChange);
  EXPECT_LT(mean(e_gated, 600, 700), 0.3 * mean(e_fixed, 600, 700));

  // No zone: every sample adapts.
  adapt.dead_zone_m = 0.0;
  PostureIdentifier open(model, adapt);
  (void)one_step_errors(open, data);
  EXPECT_EQ(open.adaptation_updates(), data.samples());
}

// What the adaptation does not learn from: the two steps after a lost sample (they start from
// the model's own prediction) and every sample while the controller holds it.
TEST(Online, NoLearningAfterALostSampleOrWhileHeld) {
  const IdentifierModel model = trained_model();
  const IdentificationData data = mass_doubling_data();
  AdaptationSettings adapt;
  adapt.enabled = true;  // no zone: every usable sample updates
  const Pose lost = Pose::Constant(std::nan(""));

  PostureIdentifier id(model, adapt);
  id.reset(data.measured[0]);
  for (int k = 0; k < 10; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const bool dropped = k == 3 || k == 6 || k == 7;
    id.observe(dropped ? lost : data.measured[i + 1], data.torque[i]);
  }
  // Of ten samples, three were lost (3, 6, 7), and the two after each loss start from a state
  // the model predicted (4, 5; 8, 9): 0, 1 and 2 update.
  EXPECT_EQ(id.adaptation_updates(), 3);

  PostureIdentifier held(model, adapt);
  PostureIdentifier fixed(model);
  held.reset(data.measured[0]);
  fixed.reset(data.measured[0]);
  for (int k = 0; k < 50; ++k) {
    const auto i = static_cast<std::size_t>(k);
    held.hold_adaptation(k < 40);
    held.observe(data.measured[i + 1], data.torque[i]);
    fixed.observe(data.measured[i + 1], data.torque[i]);
    if (k < 40) {
      ASSERT_EQ(held.last_prediction(), fixed.last_prediction()) << k;
    }
  }
  EXPECT_EQ(held.adaptation_updates(), 10);  // the 10 samples after the hold
}

// The change detector: it fires once the gate has been open for change_after_steps in a row,
// and not while the plant stays as trained.
TEST(Online, TheChangeDetectorFiresOnAMassStepAndNotBefore) {
  const IdentifierModel model = trained_model();
  const IdentificationData data = mass_doubling_data();
  PostureIdentifier fixed(model);
  const std::vector<double> e_fixed = one_step_errors(fixed, data);
  constexpr int kChange = 200;
  const double before = std::sqrt(
      *std::max_element(e_fixed.begin(), e_fixed.begin() + kChange));  // the worst, unchanged

  AdaptationSettings adapt;
  adapt.enabled = true;
  adapt.dead_zone_m = 2.0 * before;
  adapt.initial_covariance = 1e-3;
  adapt.change_after_steps = 4.0;
  PostureIdentifier detecting(model, adapt);
  detecting.reset(data.measured[0]);
  for (int k = 0; k < data.samples(); ++k) {
    const auto i = static_cast<std::size_t>(k);
    detecting.observe(data.measured[i + 1], data.torque[i]);
    if (k < kChange) {
      ASSERT_EQ(detecting.changes_detected(), 0) << k;
    }
  }
  EXPECT_GE(detecting.changes_detected(), 1);
  // It relearns faster than the same small trust without the detector.
  adapt.change_after_steps = 0.0;
  PostureIdentifier slow(model, adapt);
  const std::vector<double> e_detecting = one_step_errors(detecting, data);
  const std::vector<double> e_slow = one_step_errors(slow, data);
  EXPECT_EQ(slow.changes_detected(), 0);
  EXPECT_LT(mean(e_detecting, kChange, kChange + 100), mean(e_slow, kChange, kChange + 100));
}

TEST(Online, TheDeadZoneSettingsAreChecked) {
  for (const auto& [zone, noise, window] :
       {std::tuple{-1e-3, 0.0, 5.0}, std::tuple{0.0, std::nan(""), 5.0},
        std::tuple{0.0, 0.0, 0.5}}) {
    AdaptationSettings a;
    a.dead_zone_m = zone;
    a.position_noise_std_m = noise;
    a.gate_window = window;
    EXPECT_THROW(a.validate(), std::invalid_argument) << zone << " " << noise << " " << window;
  }
}

}  // namespace

namespace {
// The poses of data.measured at the model's step, and in between (m samples of one step) the
// same robot's poses at the control rate: a straight-line blend is enough, the phases of the
// identifier only ever see the poses m samples apart.
Pose between(const IdentificationData& data, int j, int phase, int m) {
  const Pose& a = data.measured[static_cast<std::size_t>(j)];
  const Pose& b = data.measured[static_cast<std::size_t>(j + 1)];
  return a + (b - a) * (static_cast<double>(phase) / m);
}
}  // namespace

// With m control phases and the torque held over each model step, the phase that observes at
// the model's steps is the single-rate identifier; the present state is always the newest.
TEST(Online, ThePhaseAtTheModelsStepIsTheSingleRateIdentifier) {
  const IdentificationData data = anpc_test::small_data(60, 3);
  const IdentifierModel model =
      anpc_test::random_model(ModelForm::Increment, IncrementCoordinates::Arc, 5);
  constexpr int kPhases = 4;
  PostureIdentifier single(model), phased(model);
  phased.set_control_phases(kPhases);
  EXPECT_EQ(phased.control_phases(), kPhases);
  single.reset(data.measured[0]);
  phased.reset(data.measured[0]);
  const int n = single.state_size();
  Eigen::VectorXd a(n), b(n);
  for (int j = 0; j + 1 < data.samples(); ++j) {
    const Torques& tau = data.torque[static_cast<std::size_t>(j)];
    // The first sample of the step (phase 1) up to the one that ends it (phase 0, k = m (j + 1)).
    for (int p = 1; p <= kPhases; ++p) phased.observe(between(data, j, p, kPhases), tau);
    single.observe(data.measured[static_cast<std::size_t>(j + 1)], tau);
    single.current_state(a);
    phased.current_state(b);
    ASSERT_LT((a - b).cwiseAbs().maxCoeff(), 1e-12) << "step " << j;
  }
  // Between the model's steps the present state is the newest phase's: its pose the newest
  // measurement.
  phased.observe({0.5, 0.25, 0.125}, data.torque[0]);
  phased.current_state(b);
  EXPECT_EQ(b.head<3>(), Pose(0.5, 0.25, 0.125));
}

// A step whose torques varied within it is no pattern the model learnt: it adapts only on the
// steps whose torques were held.
TEST(Online, PhasesAdaptOnlyOnStepsWithHeldTorques) {
  AdaptationSettings adapt;
  adapt.enabled = true;
  const IdentificationData data = mass_doubling_data();
  for (const bool held : {true, false}) {
    PostureIdentifier id(trained_model(), adapt);
    id.set_control_phases(2);
    id.reset(data.measured[0]);
    for (int j = 0; j + 1 < data.samples(); ++j) {
      const Torques& tau = data.torque[static_cast<std::size_t>(j)];
      // The same mean over the step; unheld, half of it early and half late.
      const Torques wobble = held ? Torques::Zero() : Torques(tau.cwiseAbs() + Torques(0.05, 0.05));
      id.observe(between(data, j, 1, 2), tau + wobble);
      id.observe(data.measured[static_cast<std::size_t>(j + 1)], tau - wobble);
    }
    if (held) {
      EXPECT_GT(id.adaptation_updates(), 0);
    } else {
      EXPECT_EQ(id.adaptation_updates(), 0);
    }
  }
}

TEST(Online, ControlPhasesAreChecked) {
  PostureIdentifier id(anpc_test::random_model(ModelForm::Increment, IncrementCoordinates::Arc, 4));
  EXPECT_THROW(id.set_control_phases(0), std::invalid_argument);
  EXPECT_THROW(id.set_control_phases(1001), std::invalid_argument);
}
