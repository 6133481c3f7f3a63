// Known-value tests of the plant (eqs. 4, 8, 9): closed forms, saturation, parameter events,
// substep poses and the validation of settings.
#include "anpc/plant/robot.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "anpc/plant/plants.hpp"
#include "anpc_test/eigen_assert.hpp"
#include "torque_sequence.hpp"

namespace {
using anpc::PlantState;
using anpc::Pose;
using anpc::Torques;
using anpc::plant::Disturbance;
using anpc::plant::DisturbanceTerm;
using anpc::plant::integrate_interval;
using anpc::plant::ParameterEvent;
using anpc::plant::Parameters;
using anpc::plant::Robot;
using anpc::plant::TorqueLimits;

// The paper's parameters, written out rather than read from the library.
constexpr double kMass = 0.65, kInertia = 0.36, kAxle = 0.105, kRadius = 0.033;
constexpr double kTs = 0.5;

Robot robot_with(Disturbance d = {}, int panels = Robot::Settings{}.panels_per_sample) {
  Robot::Settings s;
  s.disturbance = std::move(d);
  s.panels_per_sample = panels;
  return Robot(s);
}

// Composite Simpson rule of f over [a, b] with n (even) intervals.
double simpson(const std::function<double(double)>& f, double a, double b, int n = 20000) {
  const double h = (b - a) / n;
  double sum = f(a) + f(b);
  for (int i = 1; i < n; ++i) sum += (i % 2 == 1 ? 4.0 : 2.0) * f(a + i * h);
  return sum * h / 3.0;
}

TEST(Parameters, GainsArePapersFormulas) {
  const Parameters p;
  EXPECT_DOUBLE_EQ(p.linear_gain(), 1.0 / (kMass * kRadius));
  EXPECT_DOUBLE_EQ(p.angular_gain(), kAxle / (2.0 * kRadius * kInertia));
  EXPECT_NEAR(p.linear_gain(), 46.62, 0.01);  // 1 / (M r): docs/paper-notes.md sec. 1
  EXPECT_NEAR(p.angular_gain(), 4.419, 0.001);
}

TEST(Robot, EqualTorquesFromRestGoStraight) {
  Robot robot = robot_with();
  const double heading = 0.3;
  robot.reset(PlantState{0.2, -0.1, heading, 0, 0});
  const double tau = 0.002;
  for (int k = 1; k <= 10; ++k) {
    robot.step(Torques(tau, tau), kTs);
    const double t = k * kTs;
    const double v = 2 * tau * t / (kMass * kRadius);  // v = 2 tau t / (M r)
    const double s = tau * t * t / (kMass * kRadius);  // its integral
    ASSERT_NEAR(robot.time_s(), t, 1e-15);
    EXPECT_NEAR(robot.state().v_mps, v, 1e-13);
    EXPECT_NEAR(robot.state().x_m, 0.2 + s * std::cos(heading), 1e-13);
    EXPECT_NEAR(robot.state().y_m, -0.1 + s * std::sin(heading), 1e-13);
    EXPECT_EQ(robot.state().theta_rad, heading);
    EXPECT_EQ(robot.state().omega_radps, 0.0);
  }
  // Check the magnitude once against a hand computation: 0.002 N m for 5 s.
  EXPECT_NEAR(robot.state().v_mps, 0.9324, 1e-4);
}

TEST(Robot, OppositeTorquesTurnOnTheSpot) {
  Robot robot = robot_with();
  robot.reset(PlantState{1.0, 2.0, 0.5, 0, 0});
  const double tau_left = 0.05;
  const Torques tau(-tau_left, tau_left);  // (tau_R, tau_L): larger left torque
  const double alpha = kAxle * (tau(1) - tau(0)) / (2 * kRadius * kInertia);
  ASSERT_GT(alpha, 0.0);
  for (int k = 1; k <= 8; ++k) {
    robot.step(tau, kTs);
    const double t = k * kTs;
    EXPECT_NEAR(robot.state().omega_radps, alpha * t, 1e-13);
    EXPECT_NEAR(robot.state().theta_rad, 0.5 + 0.5 * alpha * t * t, 1e-12);
    EXPECT_EQ(robot.state().v_mps, 0.0);
    EXPECT_EQ(robot.state().x_m, 1.0);
    EXPECT_EQ(robot.state().y_m, 2.0);
  }
  // The paper's sign: a larger LEFT torque turns counter-clockwise, the mirror clockwise.
  Robot mirror = robot_with();
  mirror.step(Torques(tau_left, -tau_left), kTs);
  EXPECT_NEAR(mirror.state().omega_radps, -alpha * kTs, 1e-14);
}

TEST(Robot, PaperDisturbanceAloneIsIntegratedExactly) {
  Robot robot = robot_with(Disturbance::paper());
  const double theta0 = 0.2;
  robot.reset(PlantState{0, 0, theta0, 0, 0});
  // d = 0.01 sin(2t) on both channels: v = omega = 0.005 (1 - cos 2t),
  // theta = theta0 + 0.005 (t - sin(2t) / 2).
  const auto v_exact = [](double t) { return 0.005 * (1 - std::cos(2 * t)); };
  const auto theta_exact = [&](double t) { return theta0 + 0.005 * (t - 0.5 * std::sin(2 * t)); };
  for (int k = 1; k <= 40; ++k) {
    robot.step(Torques::Zero(), kTs);
    const double t = k * kTs;
    EXPECT_NEAR(robot.state().v_mps, v_exact(t), 1e-15);
    EXPECT_NEAR(robot.state().omega_radps, v_exact(t), 1e-15);
    EXPECT_NEAR(robot.state().theta_rad, theta_exact(t), 1e-14);
  }
  // x and y have no closed form here: quadrature of v cos(theta), v sin(theta).
  const double T = robot.time_s();
  EXPECT_NEAR(robot.state().x_m,
              simpson([&](double t) { return v_exact(t) * std::cos(theta_exact(t)); }, 0, T),
              1e-13);
  EXPECT_NEAR(robot.state().y_m,
              simpson([&](double t) { return v_exact(t) * std::sin(theta_exact(t)); }, 0, T),
              1e-13);
}

TEST(Robot, DisturbanceUsesAbsoluteTime) {
  // Started at t0 = 3 s, v(t) = int_t0^t d = 0.005 (cos 2 t0 - cos 2t).
  Robot robot = robot_with(Disturbance::paper());
  const double t0 = 3.0;
  robot.reset(PlantState{}, t0);
  for (int k = 0; k < 6; ++k) robot.step(Torques::Zero(), kTs);
  const double t = t0 + 6 * kTs;
  EXPECT_NEAR(robot.state().v_mps, 0.005 * (std::cos(2 * t0) - std::cos(2 * t)), 1e-15);
  const double theta =
      0.005 * (std::cos(2 * t0) * (t - t0) - 0.5 * (std::sin(2 * t) - std::sin(2 * t0)));
  EXPECT_NEAR(robot.state().theta_rad, theta, 1e-15);
}

TEST(Robot, ConstantDisturbanceAccelerates) {
  Disturbance d;
  d.linear = {DisturbanceTerm::constant(0.04)};
  d.angular = {DisturbanceTerm::constant(-0.02)};
  Robot linear_only = robot_with({{DisturbanceTerm::constant(0.04)}, {}});
  linear_only.reset(PlantState{0, 0, 1.0, 0, 0});
  Robot both = robot_with(d);
  for (int k = 0; k < 7; ++k) {
    linear_only.step(Torques::Zero(), kTs);
    both.step(Torques::Zero(), kTs);
  }
  const double t = 7 * kTs;
  EXPECT_NEAR(linear_only.state().v_mps, 0.04 * t, 1e-15);
  EXPECT_NEAR(linear_only.state().x_m, 0.02 * t * t * std::cos(1.0), 1e-14);
  EXPECT_NEAR(linear_only.state().y_m, 0.02 * t * t * std::sin(1.0), 1e-14);
  EXPECT_NEAR(both.state().omega_radps, -0.02 * t, 1e-15);
  EXPECT_NEAR(both.state().theta_rad, -0.01 * t * t, 1e-15);
  // x = int 0.04 s cos(-0.01 s^2) ds = 2 sin(0.01 t^2), y = int 0.04 s sin(-0.01 s^2) = 2 (cos -
  // 1).
  EXPECT_NEAR(both.state().x_m, 2.0 * std::sin(0.01 * t * t), 1e-13);
  EXPECT_NEAR(both.state().y_m, 2.0 * (std::cos(0.01 * t * t) - 1.0), 1e-13);
}

TEST(Robot, StepDisturbanceStartsAtItsTimeInsideASample) {
  // The step starts at 1.3 s, inside the sample [1.0, 1.5] and inside an internal panel.
  const double start = 1.3, a = 0.05, b = -0.08;
  Robot robot = robot_with({{DisturbanceTerm::step(a, start)}, {}});
  Robot turning =
      robot_with({{DisturbanceTerm::step(a, start)}, {DisturbanceTerm::step(b, start)}});
  for (int k = 1; k <= 8; ++k) {
    robot.step(Torques::Zero(), kTs);
    turning.step(Torques::Zero(), kTs);
    const double t = k * kTs;
    const double d = std::max(0.0, t - start);
    EXPECT_NEAR(robot.state().v_mps, a * d, 1e-15);
    EXPECT_NEAR(robot.state().x_m, 0.5 * a * d * d, 1e-14);
    EXPECT_EQ(robot.state().y_m, 0.0);
    EXPECT_NEAR(turning.state().theta_rad, 0.5 * b * d * d, 1e-15);
    // x = int a u cos(b u^2 / 2) du = (a / b) sin(b d^2 / 2), y = (a / b) (1 - cos(b d^2 / 2)).
    EXPECT_NEAR(turning.state().x_m, a / b * std::sin(0.5 * b * d * d), 1e-13);
    EXPECT_NEAR(turning.state().y_m, a / b * (1.0 - std::cos(0.5 * b * d * d)), 1e-13);
  }
}

TEST(Robot, TorquesSaturatePerWheelAndStepReturnsThem) {
  Robot::Settings s;
  s.limits = TorqueLimits{0.01, 0.02};
  s.disturbance = Disturbance::paper();
  Robot limited(s);
  s.limits = {};
  Robot free(s);
  const std::vector<std::pair<Torques, Torques>> cases = {
      {Torques(0.05, -0.05), Torques(0.01, -0.02)},
      {Torques(-0.5, 0.015), Torques(-0.01, 0.015)},
      {Torques(0.004, 0.03), Torques(0.004, 0.02)},
      {Torques(0.003, -0.001), Torques(0.003, -0.001)},
  };
  for (const auto& [command, applied] : cases) {
    EXPECT_MATRIX_NEAR(limited.step(command, kTs), applied, 0.0);
    EXPECT_MATRIX_NEAR(free.step(applied, kTs), applied, 0.0);
    const PlantState& a = limited.state();
    const PlantState& b = free.state();
    EXPECT_EQ(a.x_m, b.x_m);
    EXPECT_EQ(a.y_m, b.y_m);
    EXPECT_EQ(a.theta_rad, b.theta_rad);
    EXPECT_EQ(a.v_mps, b.v_mps);
    EXPECT_EQ(a.omega_radps, b.omega_radps);
  }
  EXPECT_TRUE(TorqueLimits(0.01, 0.02).active());
  EXPECT_FALSE(TorqueLimits().active());
}

Eigen::Matrix<double, 5, 1> as_vector(const PlantState& s) {
  return (Eigen::Matrix<double, 5, 1>() << s.x_m, s.y_m, s.theta_rad, s.v_mps, s.omega_radps)
      .finished();
}

TEST(Robot, ParameterEventInsideASampleTakesEffectAtItsTime) {
  const Parameters before;
  Parameters after = before;
  after.mass_kg = 2.0 * before.mass_kg;
  after.inertia_kgm2 = 1.5 * before.inertia_kgm2;
  Robot::Settings s;
  s.disturbance = Disturbance::paper();
  s.events = {ParameterEvent{10.25, after}};
  Robot robot(s);
  const PlantState initial{0.75, -0.25, std::numbers::pi / 2, 0, 0};
  robot.reset(initial);

  const auto torques = anpc_test::bounded_prbs_torques(24, {.seed = 3});
  PlantState reference = initial;  // the two parts integrated separately, finely
  for (int k = 0; k < 24; ++k) {
    const double t0 = k * kTs;
    EXPECT_EQ(robot.parameters(), t0 < 10.25 ? before : after) << "at t = " << t0;
    robot.step(torques[k], kTs);
    if (t0 < 10.0 || t0 >= 10.5) {
      reference = integrate_interval(t0 < 10.0 ? before : after, s.disturbance, reference, t0, kTs,
                                     torques[k], 64);
    } else {  // the sample [10.0, 10.5] is cut at 10.25
      reference = integrate_interval(before, s.disturbance, reference, 10.0, 0.25, torques[k], 64);
      reference = integrate_interval(after, s.disturbance, reference, 10.25, 0.25, torques[k], 64);
    }
    EXPECT_MATRIX_NEAR(as_vector(robot.state()), as_vector(reference), 1e-12) << "k = " << k;
  }
  EXPECT_EQ(robot.parameters(), after);

  // Had the change been applied at the sample boundary instead, the state would differ clearly.
  Robot::Settings late = s;
  late.events = {ParameterEvent{10.5, after}};
  Robot late_robot(late);
  late_robot.reset(initial);
  for (int k = 0; k < 24; ++k) late_robot.step(torques[k], kTs);
  EXPECT_GT(std::abs(late_robot.state().v_mps - robot.state().v_mps), 1e-3);
}

TEST(Robot, EventsAreSortedAndTheLastOneAtATimeWins) {
  Parameters heavy;
  heavy.mass_kg = 1.3;
  Parameters heavier;
  heavier.mass_kg = 2.6;
  Robot::Settings s;
  s.events = {ParameterEvent{2.0, heavier}, ParameterEvent{1.0, heavy}};
  Robot robot(s);
  EXPECT_EQ(robot.parameters(), Parameters{});
  robot.step(Torques::Zero(), 1.0);
  EXPECT_EQ(robot.parameters(), heavy);
  robot.step(Torques::Zero(), 1.0);
  EXPECT_EQ(robot.parameters(), heavier);
  robot.reset(PlantState{}, 1.5);
  EXPECT_EQ(robot.parameters(), heavy);
  // Equal torques over [1.5, 2.5] with the mass changing at 2.0: v = 2 tau (0.5/(M1 r) + 0.5/(M2
  // r)).
  const double tau = 0.001;
  robot.step(Torques(tau, tau), 1.0);
  EXPECT_NEAR(robot.state().v_mps, 2 * tau * 0.5 / kRadius * (1 / 1.3 + 1 / 2.6), 1e-15);

  // Several events out of order, two at one time: the one given later wins.
  Parameters light;
  light.mass_kg = 0.5;
  s.events = {ParameterEvent{3.0, light}, ParameterEvent{1.0, heavy}, ParameterEvent{2.0, heavy},
              ParameterEvent{1.0, heavier}, ParameterEvent{0.5, light}};
  Robot many(s);
  const std::vector<std::pair<double, Parameters>> expected = {
      {0.25, Parameters{}}, {0.75, light}, {1.5, heavier}, {2.5, heavy}, {3.5, light}};
  for (const auto& [t, p] : expected) {
    many.reset(PlantState{}, t);
    EXPECT_EQ(many.parameters(), p) << "t = " << t;
  }
}

TEST(Robot, SubstepPosesAreFilledAndConsistent) {
  for (int panels : {1, 2, 5, 16}) {
    SCOPED_TRACE(panels);
    Robot::Settings s;
    s.disturbance = Disturbance::paper();
    s.panels_per_sample = panels;
    Robot robot(s);
    const PlantState s0{0.75, -0.25, 1.2, 0.3, -0.4};
    robot.reset(s0, 2.0);
    const Torques tau(0.002, 0.05);
    std::vector<Pose> poses(panels, Pose::Constant(std::nan("")));
    std::vector<Pose> expected(panels);
    robot.step(tau, kTs, poses);
    const PlantState end =
        integrate_interval(s.parameters, s.disturbance, s0, 2.0, kTs, tau, panels, expected);
    EXPECT_MATRIX_NEAR(poses.back(), robot.state().pose(), 0.0);
    EXPECT_MATRIX_NEAR(as_vector(end), as_vector(robot.state()), 1e-14);
    for (int i = 0; i < panels; ++i) {
      EXPECT_MATRIX_NEAR(poses[i], expected[i], 1e-14) << "panel " << i;
      // Each panel pose is the fine integral up to the end of that panel.
      const PlantState fine =
          integrate_interval(s.parameters, s.disturbance, s0, 2.0, kTs * (i + 1) / panels, tau, 64);
      // (one 0.5 s panel of 4-point Gauss-Legendre is accurate to about 1e-11 here)
      EXPECT_MATRIX_NEAR(poses[i], fine.pose(), panels == 1 ? 1e-10 : 1e-12) << "panel " << i;
    }
  }
}

TEST(Robot, ShorterSubstepSpanIsFilledAsFarAsItGoes) {
  Robot::Settings s;
  s.panels_per_sample = 4;
  Robot robot(s), reference(s);
  std::array<Pose, 4> all;
  std::array<Pose, 2> first_two;
  robot.step(Torques(0.001, 0.003), kTs, first_two);
  reference.step(Torques(0.001, 0.003), kTs, all);
  EXPECT_MATRIX_NEAR(first_two[0], all[0], 0.0);
  EXPECT_MATRIX_NEAR(first_two[1], all[1], 0.0);
  EXPECT_MATRIX_NEAR(robot.state().pose(), all[3], 0.0);
}

TEST(IntegrateInterval, StepDisturbanceInsideAPanelKeepsFullAccuracy) {
  // One panel over [0, 0.5] with steps starting at 0.2 s (linear) and 0.35 s (angular).
  const double a = 0.3, b = -0.4, t_v = 0.2, t_w = 0.35;
  const Disturbance d{{DisturbanceTerm::step(a, t_v)}, {DisturbanceTerm::step(b, t_w)}};
  const PlantState end =
      integrate_interval(Parameters{}, d, PlantState{}, 0.0, kTs, Torques::Zero(), 1);
  const double T = kTs;
  EXPECT_NEAR(end.v_mps, a * (T - t_v), 1e-15);
  EXPECT_NEAR(end.omega_radps, b * (T - t_w), 1e-15);
  EXPECT_NEAR(end.theta_rad, 0.5 * b * (T - t_w) * (T - t_w), 1e-15);
  const auto v = [&](double t) { return a * std::max(0.0, t - t_v); };
  const auto theta = [&](double t) { return 0.5 * b * std::pow(std::max(0.0, t - t_w), 2); };
  const auto xdot = [&](double t) { return v(t) * std::cos(theta(t)); };
  const auto ydot = [&](double t) { return v(t) * std::sin(theta(t)); };
  EXPECT_NEAR(end.x_m, simpson(xdot, t_v, t_w) + simpson(xdot, t_w, T), 1e-15);
  EXPECT_NEAR(end.y_m, simpson(ydot, t_w, T), 1e-15);
}

TEST(Robot, SubstepPosesWithAnEventInsideTheSample) {
  Parameters after;
  after.mass_kg = 1.3;
  Robot::Settings s;
  s.events = {ParameterEvent{0.3, after}};
  s.panels_per_sample = 4;
  Robot robot(s);
  robot.reset(PlantState{0, 0, 0, 0.1, 0.2});
  std::array<Pose, 4> poses;
  poses.fill(Pose::Constant(std::nan("")));
  robot.step(Torques(0.001, 0.003), kTs, poses);
  for (const Pose& p : poses) EXPECT_TRUE(p.allFinite());
  EXPECT_MATRIX_NEAR(poses.back(), robot.state().pose(), 0.0);
  EXPECT_LT(poses[0].x(), poses[1].x());
  EXPECT_LT(poses[2].x(), poses[3].x());
}

TEST(Robot, RejectsBadSettings) {
  const auto make = [](auto modify) {
    Robot::Settings s;
    modify(s);
    return Robot(s);
  };
  EXPECT_THROW(make([](Robot::Settings& s) { s.parameters.mass_kg = 0; }), std::invalid_argument);
  EXPECT_THROW(make([](Robot::Settings& s) { s.parameters.inertia_kgm2 = -1; }),
               std::invalid_argument);
  EXPECT_THROW(make([](Robot::Settings& s) { s.parameters.axle_length_m = std::nan(""); }),
               std::invalid_argument);
  EXPECT_THROW(make([](Robot::Settings& s) { s.parameters.wheel_radius_m = INFINITY; }),
               std::invalid_argument);
  EXPECT_THROW(make([](Robot::Settings& s) { s.panels_per_sample = 0; }), std::invalid_argument);
  EXPECT_THROW(make([](Robot::Settings& s) { s.limits.max_abs_left_Nm = 0; }),
               std::invalid_argument);
  EXPECT_THROW(make([](Robot::Settings& s) { s.limits.max_abs_right_Nm = -0.1; }),
               std::invalid_argument);
  EXPECT_THROW(make([](Robot::Settings& s) { s.limits.max_abs_right_Nm = std::nan(""); }),
               std::invalid_argument);
  EXPECT_THROW(make([](Robot::Settings& s) {
                 s.events = {ParameterEvent{std::nan(""), {}}};
               }),
               std::invalid_argument);
  EXPECT_THROW(make([](Robot::Settings& s) {
                 Parameters bad;
                 bad.mass_kg = -1;
                 s.events = {ParameterEvent{1.0, bad}};
               }),
               std::invalid_argument);
  EXPECT_NO_THROW(make([](Robot::Settings& s) { s.limits = TorqueLimits{0.1, 0.2}; }));
}

TEST(Robot, ResetRestoresStateAndTime) {
  Robot robot = robot_with(Disturbance::paper());
  robot.step(Torques(0.01, 0.02), kTs);
  const PlantState s{1, 2, 3, 0.1, 0.2};
  robot.reset(s, 7.5);
  EXPECT_EQ(robot.time_s(), 7.5);
  EXPECT_MATRIX_NEAR(as_vector(robot.state()), as_vector(s), 0.0);
}

}  // namespace

namespace {
// A plant of the user's own: make_plant hands the robot settings to its factory, and refuses a
// missing factory or one that makes nothing.
TEST(MakePlant, ACustomEngineMakesThePlantOfItsFactory) {
  anpc::plant::Robot::Settings settings;
  settings.parameters.mass_kg = 2.0;
  anpc::plant::EngineSettings engine;
  engine.engine = anpc::plant::Engine::Custom;
  EXPECT_THROW((void)anpc::plant::make_plant(settings, engine), std::invalid_argument);
  double seen_mass = 0.0;
  engine.custom = std::make_shared<const anpc::plant::PlantFactory>(
      [&seen_mass](const anpc::plant::Robot::Settings& s) -> std::unique_ptr<anpc::plant::Plant> {
        seen_mass = s.parameters.mass_kg;
        return std::make_unique<anpc::plant::Robot>(s);
      });
  const auto plant = anpc::plant::make_plant(settings, engine);
  ASSERT_NE(plant, nullptr);
  EXPECT_EQ(seen_mass, 2.0);
  EXPECT_EQ(anpc::plant::to_string(engine.engine), "custom");
  EXPECT_FALSE(anpc::plant::engine_from_string("custom").has_value());  // a file cannot name code
  engine.custom = std::make_shared<const anpc::plant::PlantFactory>(
      [](const anpc::plant::Robot::Settings&) { return std::unique_ptr<anpc::plant::Plant>(); });
  EXPECT_THROW((void)anpc::plant::make_plant(settings, engine), std::invalid_argument);
}
}  // namespace
