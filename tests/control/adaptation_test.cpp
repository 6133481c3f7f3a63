// Online adaptation in closed loop: the robot's mass doubles mid-run (a payload picked up) on the
// paper's lemniscate with the paper's disturbance. The neural predictor was trained on the
// nominal plant; with its online adaptation on, the controller tracks better after the change and
// the identifier's one-step predictions are better than with it off.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <vector>

#include "anpc/sim/closed_loop.hpp"
#include "anpc/sim/scenario.hpp"
#include "predictive_support.hpp"

namespace {
using anpc::Status;
using namespace anpc::control;
namespace ident = anpc::ident;
namespace plant = anpc::plant;
namespace sim = anpc::sim;

constexpr double kChange_s = 20.0;

// The predictive controller, recording the identifier's one-step prediction error of each
// sample (PostureIdentifier::last_prediction_error after the step's observe).
class Recording final : public Controller {
 public:
  Recording(PredictiveController& inner, const ident::PostureIdentifier& identifier)
      : inner_(inner), identifier_(identifier) {}
  void reset(const anpc::Pose& initial) override {
    inner_.reset(initial);
    errors_.clear();
  }
  Status step(const ControlInput& input, ControlOutput& output) noexcept override {
    const Status s = inner_.step(input, output);
    errors_.push_back(identifier_.last_prediction_error());  // the test owns the reserve
    return s;
  }
  [[nodiscard]] int horizon() const override { return inner_.horizon(); }
  [[nodiscard]] std::string_view name() const override { return inner_.name(); }
  std::vector<double> errors_;

 private:
  PredictiveController& inner_;
  const ident::PostureIdentifier& identifier_;
};

struct Figures {
  double rms_position_after_m = 0.0;   // over t >= from
  double mean_prediction_error = 0.0;  // mean |q_m - q|^2 over t >= from
  int bad_status = 0;
};

sim::Scenario mass_change_scenario(double duration_s) {
  sim::Scenario s = sim::paper_lemniscate();
  s.duration_s = duration_s;
  plant::Parameters heavy = s.robot.parameters;
  heavy.mass_kg *= 2.0;
  s.robot.events = {plant::ParameterEvent{kChange_s, heavy}};
  return s;
}

// The figures over the samples with from_s <= t < to_s.
Figures run(const ident::IdentifierModel& model, const ident::AdaptationSettings& adaptation,
            double duration_s, double from_s, double to_s = 1e9) {
  const sim::Scenario s = mass_change_scenario(duration_s);
  ident::PostureIdentifier identifier(model, adaptation);
  ModelInverseFeedforward ff(s.robot.parameters, s.sample_time_s);  // believes the nominal mass
  PredictiveController controller(anpc_test::track_context(s), anpc_test::track_settings(s),
                                  identifier, ff);
  Recording recording(controller, identifier);
  recording.errors_.reserve(1000);
  const auto reference = sim::make_trajectory(s.trajectory);
  const sim::RunResult r =
      sim::run_closed_loop(sim::closed_loop_settings(s, *reference), *reference, recording);
  Figures f;
  int n = 0;
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    const auto& rec = r.samples[k];
    if (rec.status == Status::NonFinite || rec.status == Status::InvalidInput) ++f.bad_status;
    if (rec.t_s + 1e-9 < from_s || rec.t_s + 1e-9 >= to_s) continue;
    f.rms_position_after_m += rec.error.head<2>().squaredNorm();
    f.mean_prediction_error += recording.errors_[k];
    ++n;
  }
  f.rms_position_after_m = std::sqrt(f.rms_position_after_m / n);
  f.mean_prediction_error /= n;
  return f;
}

class Adaptation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = new ident::IdentifierModel(anpc_test::trained_identifier());
  }
  static void TearDownTestSuite() {
    delete model_;
    model_ = nullptr;
  }
  static ident::IdentifierModel* model_;
};
ident::IdentifierModel* Adaptation::model_ = nullptr;

std::ostream& operator<<(std::ostream& out, const Figures& f) {
  return out << "RMS position error " << f.rms_position_after_m << " m, mean one-step error "
             << f.mean_prediction_error << " m^2";
}

TEST_F(Adaptation, TheMassChangeHurtsWithoutAdaptation) {
  // The scenario means something: without adaptation the change multiplies the errors.
  const ident::AdaptationSettings off;
  const Figures before = run(*model_, off, 50.0, 10.0, kChange_s);
  const Figures after = run(*model_, off, 50.0, kChange_s);
  std::cout << "adaptation off, 10 s <= t < 20 s: " << before << "\n"
            << "adaptation off, t >= 20 s: " << after << "\n";
  EXPECT_GT(after.rms_position_after_m, 2.0 * before.rms_position_after_m);
  EXPECT_GT(after.mean_prediction_error, 5.0 * before.mean_prediction_error);
}

TEST_F(Adaptation, WinsWhenTheMassDoublesMidRun) {
  // Measured (Release, trained_identifier() defaults): after t = 20 s, RMS position error
  // 13.1 mm off vs 11.6 mm on, mean one-step error 9.3e-5 vs 7.4e-5 m^2; after t = 25 s,
  // 13.0 vs 11.4 mm and 9.0e-5 vs 7.0e-5. A modest win with the default forgetting (0.98) and
  // P(0) = 0.1 I: see the next test for settings that win by more.
  const ident::AdaptationSettings off;
  ident::AdaptationSettings on;
  on.enabled = true;
  for (const double from : {kChange_s, kChange_s + 5.0}) {
    SCOPED_TRACE(::testing::Message() << "after t = " << from << " s");
    const Figures f_off = run(*model_, off, 50.0, from);
    const Figures f_on = run(*model_, on, 50.0, from);
    std::cout << "after t = " << from << " s: off " << f_off << "; on " << f_on << "\n";
    EXPECT_EQ(f_off.bad_status, 0);
    EXPECT_EQ(f_on.bad_status, 0);
    EXPECT_LT(f_on.rms_position_after_m, f_off.rms_position_after_m);
    EXPECT_LT(f_on.mean_prediction_error, f_off.mean_prediction_error);
  }
}

TEST_F(Adaptation, FasterForgettingWinsClearly) {
  // RLS with forgetting 0.9 and P(0) = I (measured: RMS 9.5 mm vs 13.1 mm off after t = 20 s,
  // one-step error 5.7e-5 vs 9.3e-5 m^2).
  const ident::AdaptationSettings off;
  ident::AdaptationSettings fast;
  fast.enabled = true;
  fast.forgetting = 0.9;
  fast.initial_covariance = 1.0;
  const Figures f_off = run(*model_, off, 50.0, kChange_s);
  const Figures f_fast = run(*model_, fast, 50.0, kChange_s);
  std::cout << "after t = 20 s: off " << f_off << "; forgetting 0.9, P(0) = I: " << f_fast << "\n";
  EXPECT_EQ(f_fast.bad_status, 0);
  EXPECT_LT(f_fast.rms_position_after_m, 0.8 * f_off.rms_position_after_m);
  EXPECT_LT(f_fast.mean_prediction_error, 0.7 * f_off.mean_prediction_error);
}

}  // namespace

// The controller holds its identifier's adaptation over a sample its torques left at the limits
// or that began too far off the reference (PredictiveSettings::adapt_hold_*).
TEST_F(Adaptation, TheControllerHoldsItAtTheLimitsAndFarOffTheReference) {
  ident::AdaptationSettings open;
  open.enabled = true;  // no zone: every sample it is not held on updates
  const auto updates = [&](const auto& change) {
    sim::Scenario s = mass_change_scenario(20.0);
    ident::PostureIdentifier identifier(*model_, open);
    ModelInverseFeedforward ff(s.robot.parameters, s.sample_time_s);
    PredictiveSettings settings = anpc_test::track_settings(s);
    change(s, settings);
    PredictiveController controller(anpc_test::track_context(s), settings, identifier, ff);
    const auto reference = sim::make_trajectory(s.trajectory);
    (void)sim::run_closed_loop(sim::closed_loop_settings(s, *reference), *reference, controller);
    return identifier.adaptation_updates();
  };
  const long free = updates([](sim::Scenario&, PredictiveSettings& p) {
    p.adapt_hold_at_limits = false;
    p.adapt_hold_error_m = std::numeric_limits<double>::infinity();
  });
  EXPECT_EQ(free, 40);  // every sample of the 20 s run but the first, which no step drove
  // Held everywhere: the robot never comes within 0 m of the reference.
  EXPECT_EQ(updates([](sim::Scenario&, PredictiveSettings& p) { p.adapt_hold_error_m = 0.0; }), 0);
  // The lemniscate starts 0.25 m off: held until the robot first comes within 5 cm.
  const long off_start = updates([](sim::Scenario&, PredictiveSettings& p) {
    p.adapt_hold_at_limits = false;
    p.adapt_hold_error_m = 0.05;
  });
  EXPECT_GT(off_start, 0);
  EXPECT_LT(off_start, free);
  // Torques at their limits on every sample: held at the limits, not without.
  const auto weak = [](bool hold) {
    return [hold](sim::Scenario& s, PredictiveSettings& p) {
      s.robot.limits = {1e-4, 1e-4};  // in the context the controller is given
      p.adapt_hold_at_limits = hold;
      p.adapt_hold_error_m = std::numeric_limits<double>::infinity();
    };
  };
  EXPECT_EQ(updates(weak(true)), 0);
  EXPECT_GT(updates(weak(false)), 0);  // until the run is lost, a few seconds in
}
