// Seeded random suite of the predictive controller's invariants (ruckig style): random states,
// references, weights, limits, horizons and optimisers; every step's torque is finite and within
// the limits (by the optimiser's projection, not by clipping afterwards), every accepted
// iteration of `gradient` and `gauss-newton` lowers the cost, and an unusable input gives a
// finite torque and Status::InvalidInput.
//
// ANPC_RANDOM_CASES sets the number of cases (default 2000; CI runs 100000), ANPC_RANDOM_SEED
// the base seed. A failing case prints its seed; ANPC_RANDOM_SEED=<seed> ANPC_RANDOM_CASES=1
// replays it.
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "../ident/test_models.hpp"
#include "anpc/control/feedforward.hpp"
#include "anpc/control/nominal_predictor.hpp"
#include "anpc/control/predictive_controller.hpp"
#include "anpc/ident/identifier.hpp"
#include "anpc/plant/robot.hpp"
#include "probe_solver.hpp"

namespace {
using anpc::PlantState;
using anpc::Pose;
using anpc::Status;
using anpc::Torques;
using namespace anpc::control;
namespace ident = anpc::ident;
namespace plant = anpc::plant;

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kLimitSlack = 1e-12;

std::uint64_t env_u64(const char* name, std::uint64_t fallback) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return fallback;
  return std::strtoull(v, nullptr, 10);
}

int random_cases() {
  return static_cast<int>(std::max<std::uint64_t>(1, env_u64("ANPC_RANDOM_CASES", 2000)));
}

struct Random {
  std::mt19937_64 rng;
  explicit Random(std::uint64_t seed) : rng(seed) {}
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
  double log_uniform(double a, double b) { return std::exp(uniform(std::log(a), std::log(b))); }
  int integer(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
};

// ---- Random references ------------------------------------------------------------------------

// out[i] = q_r(t0 + i ts) of a random smooth curve (lemniscate, circle or line, eqs. 77-78 and
// their kin) with a continuous heading, or a random non-smooth sequence of poses.
void random_reference(Random& r, double ts, std::vector<Pose>& out, std::string& what) {
  const int kind = r.integer(0, 3);
  const double turns = 2.0 * kPi * r.integer(-2, 2);  // the heading's branch is arbitrary
  if (kind == 0) {
    const double cx = r.uniform(-2, 2), cy = r.uniform(-2, 2), ax = r.log_uniform(0.05, 2.0),
                 ay = r.log_uniform(0.05, 2.0), period = r.log_uniform(5.0, 200.0),
                 t0 = r.uniform(0.0, period);
    const double w = 2.0 * kPi / period;
    double previous = 0.0;
    for (std::size_t i = 0; i < out.size(); ++i) {
      const double t = t0 + static_cast<double>(i) * ts;
      const double dx = ax * w * std::cos(w * t), dy = 2.0 * ay * w * std::cos(2.0 * w * t);
      double heading = std::atan2(dy, dx);
      if (i > 0) heading = previous + anpc::wrap_angle(heading - previous);
      previous = heading;
      out[i] = {cx + ax * std::sin(w * t), cy + ay * std::sin(2.0 * w * t), heading + turns};
    }
    what = "lemniscate";
  } else if (kind == 1) {
    const double cx = r.uniform(-2, 2), cy = r.uniform(-2, 2), radius = r.log_uniform(0.05, 3.0),
                 period = r.log_uniform(5.0, 200.0) * (r.chance(0.5) ? 1.0 : -1.0),
                 phase = r.uniform(-kPi, kPi);
    const double direction = period > 0 ? 1.0 : -1.0;
    for (std::size_t i = 0; i < out.size(); ++i) {
      const double phi = phase + 2.0 * kPi * static_cast<double>(i) * ts / period;
      out[i] = {cx + radius * std::cos(phi), cy + radius * std::sin(phi),
                phi + direction * 0.5 * kPi + turns};
    }
    what = "circle";
  } else if (kind == 2) {
    const double x0 = r.uniform(-2, 2), y0 = r.uniform(-2, 2), heading = r.uniform(-kPi, kPi),
                 speed = r.uniform(-0.5, 0.5);
    for (std::size_t i = 0; i < out.size(); ++i) {
      const double d = speed * static_cast<double>(i) * ts;
      out[i] = {x0 + d * std::cos(heading), y0 + d * std::sin(heading), heading + turns};
    }
    what = "line";
  } else {
    // Jumps in position and heading, sometimes a standstill.
    Pose p(r.uniform(-2, 2), r.uniform(-2, 2), r.uniform(-3.0 * kPi, 3.0 * kPi));
    const double jump = r.log_uniform(1e-3, 1.0), turn = r.log_uniform(1e-3, 2.0 * kPi);
    for (auto& q : out) {
      q = p;
      if (!r.chance(0.2))
        p += Pose(r.uniform(-jump, jump), r.uniform(-jump, jump), r.uniform(-turn, turn));
    }
    what = "non-smooth";
  }
}

// ---- Random controllers -----------------------------------------------------------------------

struct Shared {
  // Neural predictors with random weights (their predictions are anything but physical, which is
  // the point: the invariants hold for any predictor).
  ident::PostureIdentifier increment{
      anpc_test::random_model(ident::ModelForm::Increment, ident::IncrementCoordinates::Arc, 31)};
  ident::PostureIdentifier paper{
      anpc_test::random_model(ident::ModelForm::Paper, ident::IncrementCoordinates::Arc, 32)};
  ZeroFeedforward zero;
};

struct Tally {
  std::array<std::array<long, 5>, 3> status{};  // [optimiser][status]
  long steps = 0;
  long failed_cases = 0;
};

double limit_of(Random& r) { return r.log_uniform(1e-3, 0.5); }

// Random settings and, into `context`, random speed and torque limits at sample time `ts`.
PredictiveSettings random_settings(Random& r, double ts, ControlContext& context,
                                   std::ostringstream& what) {
  PredictiveSettings s;
  MotionLimits motion;
  plant::TorqueLimits torque_limits;
  s.horizon = r.integer(1, 8);
  s.tail_steps = r.integer(0, 2);
  s.weight_step_s = 0.0;  // the weights per prediction step
  s.q = r.log_uniform(1e-2, 1e3);
  s.q_theta = r.log_uniform(1e-3, 1e2);
  s.r = r.chance(0.2) ? 0.0 : r.log_uniform(1e-4, 10.0);
  s.r_rate = r.chance(0.3) ? 0.0 : r.log_uniform(1e-3, 10.0);
  s.optimizer = static_cast<Optimizer>(r.integer(0, 2));
  s.apply = r.chance(0.8) ? ApplyRule::First : ApplyRule::Last;
  s.max_iterations = r.integer(1, 25);
  const double tolerances[3] = {0.0, 1e-9, 1e-4};
  s.tolerance = tolerances[r.integer(0, 2)];
  s.paper_learning_rate = r.log_uniform(1e-4, 10.0);
  s.warm_start = r.chance(0.8);
  s.q_v = r.chance(0.5) ? 0.0 : r.log_uniform(1e-2, 1e3);
  s.q_omega = r.chance(0.7) ? 0.0 : r.log_uniform(1e-3, 1e2);
  if (r.chance(0.3)) {
    motion = MotionLimits::none();
  } else {
    motion.max_speed_mps = r.log_uniform(0.01, 2.0);
    motion.max_reverse_speed_mps = r.chance(0.5) ? 0.0 : r.log_uniform(0.01, 2.0);
    motion.max_angular_speed_radps = r.log_uniform(0.05, 10.0);
    s.motion_limit_weight = r.log_uniform(1.0, 1e6);
  }
  const int limits = r.integer(0, 3);
  if (limits == 1) torque_limits.max_abs_right_Nm = limit_of(r);
  if (limits == 2) torque_limits.max_abs_left_Nm = limit_of(r);
  if (limits == 3) {
    torque_limits.max_abs_right_Nm = limit_of(r);
    torque_limits.max_abs_left_Nm = limit_of(r);
  }
  context = ControlContext::make(ts, torque_limits, motion, plant::Parameters{});
  what << to_string(s.optimizer) << " N " << s.horizon << " tail " << s.tail_steps << " ts " << ts
       << " q " << s.q << " q_theta " << s.q_theta << " r " << s.r << " r_rate " << s.r_rate
       << " iterations " << s.max_iterations << " tolerance " << s.tolerance << " eta "
       << s.paper_learning_rate << " q_v " << s.q_v << " q_omega " << s.q_omega << " motion "
       << motion.max_speed_mps << " " << motion.max_reverse_speed_mps << " "
       << motion.max_angular_speed_radps << " w " << s.motion_limit_weight
       << (s.apply == ApplyRule::Last ? " apply last" : "") << (s.warm_start ? "" : " cold")
       << " limits " << torque_limits.max_abs_right_Nm << " " << torque_limits.max_abs_left_Nm;
  return s;
}

// The invariants of one step on a usable input.
void check_step(PredictiveController& c, const ControlOutput& out, Status status) {
  const PredictiveSettings& s = c.settings();
  const plant::TorqueLimits& limits = c.context().limits;
  ASSERT_EQ(status, out.status);
  ASSERT_NE(status, Status::InvalidInput);
  ASSERT_TRUE(out.tau.allFinite()) << out.tau.transpose();
  ASSERT_LE(std::abs(out.tau.x()), limits.max_abs_right_Nm + kLimitSlack) << out.tau.x();
  ASSERT_LE(std::abs(out.tau.y()), limits.max_abs_left_Nm + kLimitSlack) << out.tau.y();
  if (s.apply == ApplyRule::First && status != Status::NonFinite && out.tau_ref.allFinite()) {
    // The optimiser kept tau_ref + tau' within the limits itself: nothing was clipped.
    const Torques unclipped = out.tau_ref + out.tau_feedback;
    ASSERT_LE((unclipped - out.tau).cwiseAbs().maxCoeff(), kLimitSlack)
        << "clipped after the optimiser: " << unclipped.transpose() << " -> "
        << out.tau.transpose();
  }
  if (status != Status::NonFinite) {
    // The reported cost is the cost of the corrections the step returns.
    const double final_cost = c.diagnostics().final_cost;
    ASSERT_EQ(out.cost, final_cost);
    ASSERT_EQ(c.problem().evaluate(c.corrections(), HorizonProblem::Derivatives::None), final_cost);
  }
  if (s.optimizer != Optimizer::Paper && status != Status::NonFinite) {
    const PredictiveDiagnostics& d = c.diagnostics();
    ASSERT_TRUE(d.monotone);
    ASSERT_LE(d.final_cost, d.initial_cost)
        << "initial " << d.initial_cost << " final " << d.final_cost;
    ASSERT_TRUE(std::isfinite(d.final_cost));
    ASSERT_LE(d.accepted_iterations, s.max_iterations);
  }
}

void run_case(std::uint64_t seed, Shared& shared, Tally& tally) {
  Random r(seed);
  const int predictor_kind = r.integer(0, 3);  // 0, 1: nominal; 2: increment; 3: paper form
  const double ts_choices[4] = {0.1, 0.25, 0.5, 1.0};
  const double ts = predictor_kind >= 2 ? 0.5 : ts_choices[r.integer(0, 3)];
  std::ostringstream what;
  ControlContext context;
  PredictiveSettings s = random_settings(r, ts, context, what);

  plant::Parameters believed;  // the model may be wrong about the robot
  believed.mass_kg = r.log_uniform(0.3, 1.5);
  believed.inertia_kgm2 = r.log_uniform(0.2, 0.7);
  NominalPredictor::Settings ns;
  ns.parameters = r.chance(0.5) ? plant::Parameters{} : believed;
  ns.sample_time_s = ts;
  NominalPredictor nominal(ns);
  Predictor& predictor = predictor_kind < 2    ? static_cast<Predictor&>(nominal)
                         : predictor_kind == 2 ? static_cast<Predictor&>(shared.increment)
                                               : static_cast<Predictor&>(shared.paper);
  ModelInverseFeedforward inverse(r.chance(0.5) ? plant::Parameters{} : believed, ts);
  Feedforward& ff = r.chance(0.7) ? static_cast<Feedforward&>(inverse) : shared.zero;
  what << " predictor "
       << (predictor_kind < 2    ? "nominal"
           : predictor_kind == 2 ? "inc"
                                 : "paper")
       << " ff " << ff.name();

  PredictiveController c(context, s, predictor, ff);
  const int warm_up = r.integer(0, 3);
  const std::size_t window = static_cast<std::size_t>(c.horizon()) + 1;
  std::vector<Pose> reference(window + static_cast<std::size_t>(warm_up) + 1);
  std::string kind;
  random_reference(r, ts, reference, kind);
  what << " reference " << kind << " warm-up " << warm_up;

  // The robot: near the reference or anywhere, moving.
  plant::Robot robot{plant::Robot::Settings{}};
  Pose start = reference[0];
  if (r.chance(0.5)) {
    start += Pose(r.uniform(-0.3, 0.3), r.uniform(-0.3, 0.3), r.uniform(-1.0, 1.0));
  } else {
    start = Pose(r.uniform(-3, 3), r.uniform(-3, 3), r.uniform(-4.0 * kPi, 4.0 * kPi));
  }
  robot.reset({start.x(), start.y(), start.z(), r.uniform(-0.5, 0.5), r.uniform(-2.0, 2.0)});
  c.reset(start);
  SCOPED_TRACE(::testing::Message() << "seed " << seed << ": " << what.str());

  Torques last = Torques::Zero();
  ControlOutput out;
  for (int k = 0; k <= warm_up; ++k) {
    ControlInput input;
    input.t_s = k * ts;
    input.measured_pose = robot.state().pose();
    input.reference = std::span<const Pose>(reference).subspan(static_cast<std::size_t>(k), window);
    input.last_applied = last;
    const Status status = c.step(input, out);
    ++tally.steps;
    ++tally.status[static_cast<std::size_t>(s.optimizer)][static_cast<std::size_t>(status)];
    check_step(c, out, status);
    if (::testing::Test::HasFatalFailure()) return;
    // Drive the robot with the controller's torque or a random one (a short random prior run).
    const Torques command =
        r.chance(0.5) ? out.tau : Torques(r.uniform(-0.02, 0.02), r.uniform(-0.02, 0.02));
    last = robot.step(command, ts);
  }

  // Unusable inputs: a non-finite pose, a non-finite reference pose, a window too short.
  ControlInput bad;
  bad.t_s = (warm_up + 1) * ts;
  bad.measured_pose = robot.state().pose();
  bad.last_applied = last;
  bad.reference = std::span<const Pose>(reference).subspan(0, window);
  const int defect = r.integer(0, 2);
  std::vector<Pose> broken(reference.begin(), reference.begin() + static_cast<long>(window));
  if (defect == 0) {
    const double values[3] = {std::nan(""), kInf, -kInf};
    bad.measured_pose[r.integer(0, 2)] = values[r.integer(0, 2)];
  } else if (defect == 1) {
    broken[static_cast<std::size_t>(r.integer(0, static_cast<int>(window) - 1))][r.integer(0, 2)] =
        r.chance(0.5) ? std::nan("") : kInf;
    bad.reference = broken;
  } else {
    bad.reference = std::span<const Pose>(reference).subspan(
        0, static_cast<std::size_t>(r.integer(0, static_cast<int>(window) - 1)));
  }
  const Status bad_status = c.step(bad, out);
  ++tally.steps;
  ASSERT_EQ(bad_status, Status::InvalidInput) << "defect " << defect;
  ASSERT_EQ(out.status, Status::InvalidInput);
  ASSERT_TRUE(out.tau.allFinite());
  ASSERT_LE(std::abs(out.tau.x()), context.limits.max_abs_right_Nm + kLimitSlack);
  ASSERT_LE(std::abs(out.tau.y()), context.limits.max_abs_left_Nm + kLimitSlack);

  // And the controller recovers on the next usable input.
  if (r.chance(0.2)) {
    ControlInput input;
    input.t_s = bad.t_s;
    input.measured_pose = robot.state().pose();
    input.reference = std::span<const Pose>(reference).subspan(1, window);
    input.last_applied = last;
    const Status status = c.step(input, out);
    ++tally.steps;
    check_step(c, out, status);
  }
}

TEST(ControllerInvariants, RandomStatesReferencesWeightsAndLimits) {
  const int cases = random_cases();
  const std::uint64_t base = env_u64("ANPC_RANDOM_SEED", 20110301);
  Shared shared;
  Tally tally;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < cases; ++i) {
    // Replaying one case: ANPC_RANDOM_SEED=<printed seed> ANPC_RANDOM_CASES=1.
    const std::uint64_t seed = base + static_cast<std::uint64_t>(i);
    run_case(seed, shared, tally);
    if (::testing::Test::HasFailure()) {
      ++tally.failed_cases;
      if (tally.failed_cases >= 5) break;
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << cases << " cases, " << tally.steps << " steps in " << seconds << " s\n";
  const char* names[3] = {"paper", "gradient", "gauss-newton"};
  for (std::size_t o = 0; o < 3; ++o) {
    std::cout << "  " << names[o] << ":";
    for (std::size_t st = 0; st < 5; ++st) {
      std::cout << " " << anpc::to_string(static_cast<Status>(st)) << " " << tally.status[o][st];
    }
    std::cout << "\n";
  }
  // Every optimiser was exercised.
  for (std::size_t o = 0; o < 3 && cases >= 100; ++o) {
    long total = 0;
    for (const long n : tally.status[o]) total += n;
    EXPECT_GT(total, 0) << names[o];
  }
}

}  // namespace
