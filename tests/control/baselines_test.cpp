#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>
#include <cstdlib>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "anpc/control/baselines/kanayama.hpp"
#include "anpc/control/baselines/linear_mpc.hpp"
#include "anpc/sim/closed_loop.hpp"
#include "anpc_test/allocation_counter.hpp"
#include "anpc_test/eigen_assert.hpp"
#include "anpc_test/finite_difference.hpp"

namespace {

using anpc::Pose;
using anpc::Status;
using anpc::Torques;
using namespace anpc::control;
namespace baselines = anpc::control::baselines;
namespace sim = anpc::sim;
namespace plant = anpc::plant;
namespace trajectory = anpc::trajectory;

constexpr double kPi = std::numbers::pi;

int random_cases() {
  const char* env = std::getenv("ANPC_RANDOM_CASES");
  return env != nullptr ? std::max(1, std::atoi(env)) : 200;
}

std::string thrown_message(const auto& make) {
  try {
    make();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

// ---------------------------------------------------------------------------------------------
// Shared pieces: scaling into the limits, reference motion, discretisation.

TEST(BaselinesTorqueStage, ScalingKeepsTheRatioAndTheLimits) {
  plant::TorqueLimits limits{0.05, 0.02};
  const Torques tau(0.2, -0.1);
  const Torques scaled = baselines::scale_into_limits(tau, limits);
  EXPECT_LE(std::abs(scaled.x()), 0.05);
  EXPECT_LE(std::abs(scaled.y()), 0.02);
  EXPECT_NEAR(scaled.x() / scaled.y(), tau.x() / tau.y(), 1e-12);
  EXPECT_MATRIX_NEAR(baselines::scale_into_limits(Torques(0.01, 0.01), limits), Torques(0.01, 0.01),
                     0.0);
}

TEST(BaselinesReferenceMotion, CircleGivesItsSpeedAndTurnRate) {
  trajectory::CircleSettings cs;
  cs.radius_m = 0.8;
  cs.period_s = 40.0;
  const trajectory::Circle circle(cs);
  for (double ts : {0.05, 0.5}) {
    std::vector<Pose> window(5);
    circle.sample(3.0, ts, window);
    for (int i = 0; i < 3; ++i) {
      const baselines::ReferenceMotion m = baselines::reference_motion(window, i, ts);
      EXPECT_NEAR(m.velocity.x(), 2 * kPi * 0.8 / 40.0, 1e-4) << "ts " << ts << " i " << i;
      EXPECT_NEAR(m.velocity.y(), 2 * kPi / 40.0, 1e-4);
      EXPECT_NEAR(m.acceleration.norm(), 0.0, 1e-4);
    }
  }
}

TEST(BaselinesReferenceMotion, LemniscateMatchesTheAnalyticVelocity) {
  const trajectory::Lemniscate lem;
  const double ts = 0.05;
  std::vector<Pose> window(4);
  for (double t : {1.0, 7.0, 13.0, 31.0}) {
    lem.sample(t, ts, window);
    const baselines::ReferenceMotion m = baselines::reference_motion(window, 0, ts);
    const Eigen::Vector2d v = lem.velocity(t);
    EXPECT_NEAR(m.velocity.x(), v.norm(), 2e-4) << "t " << t;
  }
}

TEST(BaselinesDiscretisation, MatchesAFineIntegrationOfTheContinuousModel) {
  LinearMpc::StateMatrix a = LinearMpc::StateMatrix::Zero();
  LinearMpc::InputMatrix b = LinearMpc::InputMatrix::Zero();
  a(0, 1) = 3.1;  // a large turn rate, as at a corner of the square, forces the halvings
  a(1, 0) = -3.1;
  a(1, 2) = 0.2;
  a(0, 3) = 1.0;
  a(2, 4) = 1.0;
  b(3, 0) = b(3, 1) = -46.6;
  b(4, 0) = 4.4;
  b(4, 1) = -4.4;
  const double ts = 0.5;
  LinearMpc::StateMatrix ad;
  LinearMpc::InputMatrix bd;
  discretise_zoh(a, b, ts, ad, bd);
  // RK4 on x' = A x + B u with unit initial states and unit inputs.
  const int steps = 20000;
  const double h = ts / steps;
  Eigen::Matrix<double, 5, 7> x = Eigen::Matrix<double, 5, 7>::Zero();  // [Phi | Gamma]
  x.leftCols<5>().setIdentity();
  const auto f = [&](const Eigen::Matrix<double, 5, 7>& s) {
    Eigen::Matrix<double, 5, 7> d;
    d.leftCols<5>() = a * s.leftCols<5>();
    d.rightCols<2>() = a * s.rightCols<2>() + b;
    return d;
  };
  for (int k = 0; k < steps; ++k) {
    const auto k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
    x += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  EXPECT_MATRIX_NEAR(ad, x.leftCols<5>().eval(), 1e-11);
  EXPECT_MATRIX_NEAR(bd, x.rightCols<2>().eval(), 1e-10);
}

// ---------------------------------------------------------------------------------------------
// Settings.

TEST(BaselinesSettings, KanayamaRejectsBadValuesByName) {
  KanayamaSettings s;
  s.k_theta_per_m = -1.0;
  EXPECT_NE(thrown_message([&] { Kanayama k({}, s); }).find("k_theta_per_m"), std::string::npos);
  s = {};
  s.velocity_loop_gain = 1.5;
  EXPECT_NE(thrown_message([&] { Kanayama k({}, s); }).find("velocity_loop_gain"),
            std::string::npos);
  // The context's too, and an estimator that disagrees with it.
  ControlContext c;
  c.sample_time_s = std::nan("");
  EXPECT_NE(thrown_message([&] { Kanayama k(c); }).find("sample_time_s"), std::string::npos);
  c = {};
  c.nominal.mass_kg = 0.0;
  EXPECT_NE(thrown_message([&] { Kanayama k(c); }).find("mass_kg"), std::string::npos);
  c = {};
  c.sample_time_s = 0.1;  // the estimator's is 0.5 s
  EXPECT_NE(thrown_message([&] { Kanayama k(c); }).find("estimator's sample_time_s"),
            std::string::npos);
  c = ControlContext::make(0.1, {}, {}, {});
  EXPECT_NO_THROW(Kanayama k(c));
}

TEST(BaselinesSettings, LinearMpcRejectsBadValuesByName) {
  LinearMpcSettings s;
  s.horizon = 0;
  EXPECT_NE(thrown_message([&] { LinearMpc m({}, s); }).find("horizon"), std::string::npos);
  s = {};
  s.input_weight = {1.0, 0.0};
  EXPECT_NE(thrown_message([&] { LinearMpc m({}, s); }).find("input_weight"), std::string::npos);
  s = {};
  s.pose_weight.z() = -0.1;
  EXPECT_NE(thrown_message([&] { LinearMpc m({}, s); }).find("pose_weight"), std::string::npos);
  ControlContext c;
  c.limits.max_abs_left_Nm = -1.0;
  EXPECT_NE(thrown_message([&] { LinearMpc m(c); }).find("max_abs_left_Nm"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Closed-loop tracking at Ts = 0.05 s.

struct TrackingCase {
  const char* name;
  bool lemniscate;
  bool disturbed;
};

double tracking_error_after_transient(Controller& controller, const TrackingCase& c,
                                      double ts = 0.05) {
  const trajectory::Circle circle;
  const trajectory::Lemniscate lemniscate;
  const trajectory::Trajectory& reference =
      c.lemniscate ? static_cast<const trajectory::Trajectory&>(lemniscate) : circle;
  sim::ClosedLoopSettings s;
  s.sample_time_s = ts;
  s.duration_s = c.lemniscate ? 50.0 : 60.0;
  s.transient_s = 10.0;
  s.initial_pose = c.lemniscate ? trajectory::Lemniscate::paper_initial_pose()
                                : Pose(circle.pose(0.0) + Pose(0.05, -0.05, 0.1));
  if (c.disturbed) s.robot.disturbance = plant::Disturbance::paper();
  const sim::RunResult run = sim::run_closed_loop(s, reference, controller);
  EXPECT_EQ(run.metrics.status_counts[static_cast<std::size_t>(Status::Ok)], run.metrics.samples);
  // At the samples and on the plant's internal steps between them.
  return std::max(run.metrics.max_position_error_at_samples_after_transient_m,
                  run.metrics.max_position_error_between_samples_m);
}

// The loop at Ts = 0.05 s.
ControlContext fast_sampling() { return ControlContext::make(0.05, {}, {}, {}); }

LinearMpcSettings mpc_at_fast_sampling(MpcModel model) {
  LinearMpcSettings s =
      model == MpcModel::Kinematic ? LinearMpcSettings::kinematic() : LinearMpcSettings{};
  s.horizon = 40;  // the same 2 s of prediction the defaults have at 0.5 s is needed
  return s;
}

const TrackingCase kCases[] = {{"circle", false, false},
                               {"lemniscate", true, false},
                               {"circle disturbed", false, true},
                               {"lemniscate disturbed", true, true}};

TEST(BaselinesTracking, KanayamaTracksAtFastSampling) {
  Kanayama controller(fast_sampling());
  for (const TrackingCase& c : kCases) {
    const double error = tracking_error_after_transient(controller, c);
    EXPECT_LT(error, c.disturbed ? 0.02 : 0.005) << c.name;
    std::printf("[ figures  ] kanayama %-22s max position error %.2f mm\n", c.name, 1e3 * error);
  }
}

TEST(BaselinesTracking, LinearMpcTracksAtFastSampling) {
  LinearMpc controller(fast_sampling(), mpc_at_fast_sampling(MpcModel::VelocityAugmented));
  for (const TrackingCase& c : kCases) {
    const double error = tracking_error_after_transient(controller, c);
    EXPECT_LT(error, c.disturbed ? 0.02 : 0.005) << c.name;
    std::printf("[ figures  ] linear_mpc %-20s max position error %.2f mm\n", c.name, 1e3 * error);
  }
}

TEST(BaselinesTracking, KinematicLinearMpcTracksAtFastSampling) {
  // Klancar and Skrjanc's model ignores the velocity lag; it is within 1 cm, not 5 mm.
  LinearMpc controller(fast_sampling(), mpc_at_fast_sampling(MpcModel::Kinematic));
  for (const TrackingCase& c : kCases) {
    const double error = tracking_error_after_transient(controller, c);
    EXPECT_LT(error, c.disturbed ? 0.02 : 0.01) << c.name;
    std::printf("[ figures  ] kinematic %-21s max position error %.2f mm\n", c.name, 1e3 * error);
  }
}

// ---------------------------------------------------------------------------------------------
// The MPC's closed form against a brute-force minimisation of its cost.

struct Problem {
  std::vector<Pose> window;
  ControlInput input;
  Eigen::Vector2d velocity{0, 0};  ///< the estimated (v, omega) the law is given
};

Problem lemniscate_problem(int window_size, double ts, double t, const Pose& offset,
                           const Eigen::Vector2d& velocity) {
  const trajectory::Lemniscate lem;
  Problem p;
  p.window.resize(static_cast<std::size_t>(window_size));
  lem.sample(t, ts, p.window);
  p.input.t_s = t;
  p.input.measured_pose = lem.pose(t) + offset;
  p.velocity = velocity;
  return p;
}

void expect_closed_form_is_the_minimiser(LinearMpc& mpc) {
  const double ts = mpc.context().sample_time_s;
  Problem p = lemniscate_problem(mpc.horizon() + 1, ts, 6.0, Pose(0.03, -0.05, 0.2), {0.1, 0.2});
  p.input.reference = p.window;
  ControlOutput out;
  ASSERT_EQ(mpc.control(p.input.measured_pose, p.velocity, p.input, out), Status::Ok);
  const auto solution = mpc.last_inputs();
  const Eigen::VectorXd u_star = Eigen::Map<const Eigen::VectorXd>(
      solution.data(), static_cast<Eigen::Index>(solution.size()));
  const auto cost = [&](const Eigen::VectorXd& u) {
    return mpc.evaluate_cost({u.data(), static_cast<std::size_t>(u.size())});
  };
  EXPECT_NEAR(out.cost, cost(u_star), 1e-12 * std::max(1.0, out.cost));

  // 1. The quadratic rebuilt from cost evaluations alone (exact for a quadratic up to rounding),
  //    solved with a different factorisation.
  const Eigen::Index n = u_star.size();
  const double h = 1e-3;
  Eigen::MatrixXd hessian(n, n);
  Eigen::VectorXd gradient(n);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  const double c0 = cost(zero);
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::VectorXd ei = zero;
    ei(i) = h;
    gradient(i) = (cost(ei) - cost(-ei)) / (2 * h);
    for (Eigen::Index j = 0; j <= i; ++j) {
      Eigen::VectorXd ej = zero;
      ej(j) = h;
      hessian(i, j) = hessian(j, i) = (cost(ei + ej) - cost(ei) - cost(ej) + c0) / (h * h);
    }
  }
  const Eigen::VectorXd brute = hessian.colPivHouseholderQr().solve(-gradient);
  EXPECT_MATRIX_NEAR(u_star, brute, 1e-6 * std::max(1.0, brute.cwiseAbs().maxCoeff()));

  // 2. The finite-difference gradient vanishes at the solution.
  const Eigen::VectorXd g_star = anpc_test::central_difference_gradient(cost, u_star, 1e-5);
  EXPECT_LT(g_star.cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, gradient.cwiseAbs().maxCoeff()));

  // 3. Every perturbation costs more.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  const double scale = std::max(1e-4, u_star.cwiseAbs().maxCoeff());
  for (int k = 0; k < 100; ++k) {
    Eigen::VectorXd du(n);
    for (Eigen::Index i = 0; i < n; ++i) du(i) = normal(rng);
    du *= 1e-2 * scale;
    EXPECT_GT(cost(u_star + du), cost(u_star));
  }
}

TEST(BaselinesLinearMpcSolution, AugmentedClosedFormMinimisesTheCost) {
  for (int n : {1, 5, 10}) {
    LinearMpcSettings s;
    s.horizon = n;
    s.velocity_weight = {0.1, 0.2};
    LinearMpc mpc({}, s);
    expect_closed_form_is_the_minimiser(mpc);
  }
}

TEST(BaselinesLinearMpcSolution, KinematicClosedFormMinimisesTheCost) {
  for (int n : {1, 5, 10}) {
    LinearMpcSettings s = LinearMpcSettings::kinematic();
    s.horizon = n;
    LinearMpc mpc({}, s);
    expect_closed_form_is_the_minimiser(mpc);
  }
}

TEST(BaselinesLinearMpcSolution, BoxConstrainedSolutionSatisfiesTheOptimalityConditions) {
  LinearMpcSettings s;
  s.horizon = 5;
  ControlContext c;
  c.limits = {0.01, 0.015};
  LinearMpc mpc(c, s);
  Problem p = lemniscate_problem(mpc.horizon() + 1, c.sample_time_s, 6.0, Pose(0.05, -0.1, 0.4),
                                 {0.0, 0.0});
  p.input.reference = p.window;
  ControlOutput out;
  ASSERT_EQ(mpc.control(p.input.measured_pose, p.velocity, p.input, out), Status::Ok);
  EXPECT_GT(out.iterations, 0) << "the limits should be active in this case";
  const auto sol = mpc.last_inputs();
  const auto lo = mpc.last_lower();
  const auto hi = mpc.last_upper();
  const Eigen::VectorXd u = Eigen::Map<const Eigen::VectorXd>(sol.data(), 10);
  const auto cost = [&](const Eigen::VectorXd& v) {
    return mpc.evaluate_cost({v.data(), static_cast<std::size_t>(v.size())});
  };
  const Eigen::VectorXd g = anpc_test::central_difference_gradient(cost, u, 1e-6);
  int active = 0;
  for (int j = 0; j < 10; ++j) {
    ASSERT_GE(u(j), lo[j] - 1e-15);
    ASSERT_LE(u(j), hi[j] + 1e-15);
    if (u(j) <= lo[j] + 1e-12) {
      EXPECT_GE(g(j), -1e-7) << j;  // pushing further down would not pay
      ++active;
    } else if (u(j) >= hi[j] - 1e-12) {
      EXPECT_LE(g(j), 1e-7) << j;
      ++active;
    } else {
      EXPECT_NEAR(g(j), 0.0, 1e-7) << j;
    }
  }
  EXPECT_GT(active, 0);
  // No feasible random point is cheaper.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    Eigen::VectorXd v(10);
    for (int j = 0; j < 10; ++j) v(j) = lo[j] + uniform(rng) * (hi[j] - lo[j]);
    EXPECT_GE(cost(v), cost(u) - 1e-12);
  }
  EXPECT_LE(std::abs(out.tau.x()), 0.01);
  EXPECT_LE(std::abs(out.tau.y()), 0.015);
}

// ---------------------------------------------------------------------------------------------
// Real-time properties.

TEST(BaselinesRealTime, StepsAllocateNothing) {
  Kanayama kanayama;
  LinearMpc mpc;
  LinearMpc kinematic({}, LinearMpcSettings::kinematic());
  ControlContext limited_context;
  limited_context.limits = {0.01, 0.01};
  LinearMpc limited(limited_context);
  Controller* controllers[] = {&kanayama, &mpc, &kinematic, &limited};
  for (Controller* c : controllers) {
    Problem p = lemniscate_problem(c->horizon() + 1, 0.5, 4.0, Pose(0.05, -0.1, 0.3), {0.0, 0.0});
    p.input.reference = p.window;
    ControlOutput out;
    c->reset(p.input.measured_pose);
    (void)c->step(p.input, out);
    long allocations = 0;
    {
      anpc_test::AllocationCounter counter;
      for (int k = 0; k < 5; ++k) {
        p.input.measured_pose.x() += 0.01;
        (void)c->step(p.input, out);
      }
      p.input.measured_pose.x() = std::nan("");
      (void)c->step(p.input, out);
      allocations = counter.count();
    }
    EXPECT_EQ(allocations, 0) << c->name();
  }
}

TEST(BaselinesRealTime, NonFiniteInputGivesAFiniteSafeTorque) {
  Kanayama kanayama;
  LinearMpc mpc;
  Controller* controllers[] = {&kanayama, &mpc};
  const double nan = std::nan("");
  const double inf = std::numeric_limits<double>::infinity();
  for (Controller* c : controllers) {
    for (int which = 0; which < 4; ++which) {
      Problem p = lemniscate_problem(c->horizon() + 1, 0.5, 4.0, Pose(0.0, 0.0, 0.0), {0.1, 0.0});
      if (which == 0) p.input.measured_pose.y() = nan;
      if (which == 1) p.input.measured_pose.z() = inf;
      if (which == 2) p.window.back().z() = nan;
      p.input.reference = p.window;
      if (which == 3) p.input.reference = std::span(p.window).first(1);  // too short a window
      ControlOutput out;
      out.tau = {nan, nan};
      EXPECT_EQ(c->step(p.input, out), Status::InvalidInput) << c->name() << " case " << which;
      EXPECT_TRUE(out.tau.allFinite());
      EXPECT_TRUE(out.tau_ref.allFinite());
      EXPECT_TRUE(out.tau_feedback.allFinite());
    }
  }
}

TEST(BaselinesRealTime, RandomStatesNeverGiveNonFiniteOrOutOfLimitTorques) {
  const plant::TorqueLimits limits{0.03, 0.02};
  ControlContext context;
  context.limits = limits;
  Kanayama kanayama(context);
  LinearMpc mpc(context);
  LinearMpc kinematic(context, LinearMpcSettings::kinematic());
  Controller* controllers[] = {&kanayama, &mpc, &kinematic};
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const trajectory::Square square;
  const trajectory::Lemniscate lem;
  const int cases = random_cases();
  for (Controller* c : controllers) {
    std::vector<Pose> window(static_cast<std::size_t>(c->horizon()) + 1);
    for (int k = 0; k < cases; ++k) {
      const double t = 40.0 * (u(rng) + 1.0);
      if (k % 2 == 0) {
        square.sample(t, 0.5, window);
      } else {
        lem.sample(t, 0.5, window);
      }
      ControlInput input;
      input.t_s = t;
      input.measured_pose = window[0] + Pose(0.5 * u(rng), 0.5 * u(rng), kPi * u(rng));
      const Eigen::Vector2d velocity(0.3 * u(rng), 1.0 * u(rng));
      input.reference = window;
      ControlOutput out;
      const Status status =
          c == &kanayama ? kanayama.control(input.measured_pose, velocity, input, out)
          : c == &mpc    ? mpc.control(input.measured_pose, velocity, input, out)
                         : kinematic.control(input.measured_pose, velocity, input, out);
      ASSERT_TRUE(status == Status::Ok || status == Status::MaxIterations) << c->name();
      ASSERT_TRUE(out.tau.allFinite()) << c->name();
      ASSERT_LE(std::abs(out.tau.x()), limits.max_abs_right_Nm) << c->name();
      ASSERT_LE(std::abs(out.tau.y()), limits.max_abs_left_Nm) << c->name();
    }
  }
}

TEST(BaselinesTracking, PaperCasesAtPaperSamplingStayFiniteAndClose) {
  // The figures themselves are in docs/baselines.md (examples/tune_baselines prints them).
  const trajectory::Lemniscate lem;
  const trajectory::Square square;
  Kanayama kanayama;
  LinearMpc mpc;
  Controller* controllers[] = {&kanayama, &mpc};
  for (Controller* c : controllers) {
    for (int which = 0; which < 2; ++which) {
      sim::ClosedLoopSettings s;
      s.sample_time_s = 0.5;
      s.duration_s = which == 0 ? 50.0 : 80.0;
      s.initial_pose = which == 0 ? trajectory::Lemniscate::paper_initial_pose()
                                  : trajectory::Square::paper_initial_pose();
      s.robot.disturbance = plant::Disturbance::paper();
      const trajectory::Trajectory& ref =
          which == 0 ? static_cast<const trajectory::Trajectory&>(lem) : square;
      const sim::Metrics m = sim::run_closed_loop(s, ref, *c).metrics;
      EXPECT_TRUE(m.mse.allFinite());
      EXPECT_EQ(m.status_counts[static_cast<std::size_t>(Status::Ok)], m.samples);
      // Regression guards a little above the measured figures; the square's corners (a heading
      // step of pi/2 in one sample) cost the linearised MPC most.
      EXPECT_LT(m.max_position_error_at_samples_after_transient_m, which == 0 ? 0.012 : 0.1)
          << c->name() << " " << ref.name();
    }
  }
}

}  // namespace
