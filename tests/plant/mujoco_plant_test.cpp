// The MuJoCo plant on the robot files of configs/robots: the paper's sign, agreement with the
// catalogue robot under small torques, slip, events and the disturbance, bad files, and a step
// that allocates nothing.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "anpc/plant/mujoco_plant.hpp"
#include "anpc/plant/robot.hpp"
#include "anpc_test/allocation_counter.hpp"

namespace {
using anpc::PlantState;
using anpc::Pose;
using anpc::Torques;
using anpc::plant::Disturbance;
using anpc::plant::DisturbanceTerm;
using anpc::plant::MujocoPlant;
using anpc::plant::MujocoSettings;
using anpc::plant::Robot;

std::string robot_path(const std::string& name) {
  return std::string(ANPC_SOURCE_DIR) + "/configs/robots/" + name;
}

MujocoSettings robot_file(const std::string& name) {
  std::ifstream in(robot_path(name));
  EXPECT_TRUE(in) << robot_path(name);
  std::ostringstream text;
  text << in.rdbuf();
  MujocoSettings s;
  s.model_xml = text.str();
  s.model_file = robot_path(name);
  return s;
}

// Replaces the first occurrence of `from` in `text`.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

Robot::Settings quiet() {
  Robot::Settings s;
  s.disturbance = Disturbance::none();
  return s;
}

TEST(MujocoPlant, DescribesThePaperRobotAsTheCatalogue) {
  const auto d = anpc::plant::describe_mujoco_robot(robot_file("paper.xml"));
  const anpc::plant::Parameters catalogue;
  EXPECT_NEAR(d.parameters.mass_kg, catalogue.mass_kg, 1e-9);
  EXPECT_NEAR(d.parameters.inertia_kgm2, catalogue.inertia_kgm2, 1e-6);
  EXPECT_NEAR(d.parameters.axle_length_m, catalogue.axle_length_m, 1e-12);
  EXPECT_NEAR(d.parameters.wheel_radius_m, catalogue.wheel_radius_m, 1e-12);
  EXPECT_TRUE(d.limits.active());
  EXPECT_LT(std::abs(d.centre_of_mass_ahead_m), 1e-6);
}

TEST(MujocoPlant, ComForwardRobotHasItsCentreOfMassAhead) {
  const auto d = anpc::plant::describe_mujoco_robot(robot_file("com-forward.xml"));
  EXPECT_NEAR(d.centre_of_mass_ahead_m, 0.03, 1e-3);
}

// A larger tau_L turns both robots counter-clockwise (the paper's sign), a larger tau_R
// clockwise, equal torques drive both straight ahead, and the wheel speeds and angles come in the
// same (R, L) order.
TEST(MujocoPlant, TurnsTheWayTheCatalogueRobotTurns) {
  MujocoPlant mujoco(robot_file("paper.xml"), quiet());
  Robot catalogue(quiet());
  const auto drive = [&](const Torques& tau) {
    mujoco.reset({});
    catalogue.reset({});
    for (int k = 0; k < 2; ++k) {
      (void)mujoco.step(tau, 0.5);
      (void)catalogue.step(tau, 0.5);
    }
    EXPECT_GT(mujoco.state().v_mps, 0.0) << tau.transpose();
    EXPECT_GT(catalogue.state().v_mps, 0.0) << tau.transpose();
  };
  for (const Torques& tau : {Torques(0.0, 0.01), Torques(0.01, 0.0)}) {
    drive(tau);
    const PlantState& m = mujoco.state();
    const PlantState& c = catalogue.state();
    EXPECT_NE(c.omega_radps, 0.0);
    EXPECT_EQ(std::signbit(m.omega_radps), std::signbit(c.omega_radps)) << tau.transpose();
    EXPECT_NEAR(m.omega_radps, c.omega_radps, 0.01 * std::abs(c.omega_radps)) << tau.transpose();
    const Eigen::Vector2d wm = mujoco.wheel_speeds_radps(), wc = catalogue.wheel_speeds_radps();
    EXPECT_EQ(wm[0] < wm[1], wc[0] < wc[1]) << tau.transpose();
    // The tyres sink into the floor a little, so they roll on a radius a few percent short of r.
    EXPECT_NEAR(m.wheel_angle_left_rad - m.wheel_angle_right_rad,
                c.wheel_angle_left_rad - c.wheel_angle_right_rad,
                0.1 * std::abs(c.wheel_angle_left_rad - c.wheel_angle_right_rad));
  }
  drive(Torques(0.005, 0.005));
  EXPECT_LT(std::abs(mujoco.state().omega_radps), 1e-6);
  EXPECT_LT(std::abs(mujoco.state().theta_rad), 1e-6);
}

// Small torques, held for a sample each: the physics engine follows eqs. 8-9 for 2 s within
// 2 mm and 1 mrad (measured: 0.85 mm at most over 100 random sequences; the light wheels' inertia
// and the contacts' compliance are the difference).
TEST(MujocoPlant, AgreesWithTheCatalogueRobotUnderSmallTorques) {
  MujocoPlant mujoco(robot_file("paper.xml"), quiet());
  Robot catalogue(quiet());
  const PlantState start{0.3, -0.2, 0.7, 0.0, 0.0};
  mujoco.reset(start);
  catalogue.reset(start);
  const std::array<Torques, 4> sequence{Torques(0.004, 0.006), Torques(0.008, 0.002),
                                        Torques(-0.002, 0.005), Torques(0.003, -0.004)};
  for (const Torques& tau : sequence) {
    (void)mujoco.step(tau, 0.5);
    (void)catalogue.step(tau, 0.5);
    const Pose dm = mujoco.state().pose(), dc = catalogue.state().pose();
    EXPECT_LT((dm - dc).head<2>().norm(), 2e-3) << mujoco.time_s();
    EXPECT_LT(std::abs(dm.z() - dc.z()), 1e-3) << mujoco.time_s();
  }
  EXPECT_EQ(mujoco.fault(), anpc::plant::PlantFault::None);
  EXPECT_LT(mujoco.last_peak_slip_mps(), 0.01);
}

TEST(MujocoPlant, ResetPlacesTheRobotAtThePose) {
  MujocoPlant mujoco(robot_file("paper.xml"), quiet());
  const PlantState at{1.25, -0.5, 2.5, 0.0, 0.0};
  mujoco.reset(at, 3.0);
  EXPECT_NEAR(mujoco.state().x_m, 1.25, 1e-12);
  EXPECT_NEAR(mujoco.state().y_m, -0.5, 1e-12);
  EXPECT_NEAR(mujoco.state().theta_rad, 2.5, 1e-12);
  EXPECT_DOUBLE_EQ(mujoco.time_s(), 3.0);
  // At rest it stays put.
  (void)mujoco.step(Torques::Zero(), 0.5);
  EXPECT_LT((mujoco.state().pose() - Pose(1.25, -0.5, 2.5)).norm(), 1e-3);
}

// The actuators' range is the plant's torque limit, and the tighter of it and the scenario's.
TEST(MujocoPlant, SaturatesToTheTighterLimit) {
  MujocoPlant mujoco(robot_file("paper.xml"), quiet());
  const double range = mujoco.description().limits.max_abs_right_Nm;
  EXPECT_EQ(mujoco.step(Torques(1.0, -1.0), 0.5), Torques(range, -range));
  Robot::Settings tight = quiet();
  tight.limits = {0.5 * range, 2.0 * range};
  MujocoPlant limited(robot_file("paper.xml"), tight);
  EXPECT_EQ(limited.step(Torques(1.0, -1.0), 0.5), Torques(0.5 * range, -range));
}

// On friction 0.3, a torque well past the file's range spins the wheels: slip is seen. Within
// the range the wheels roll.
TEST(MujocoPlant, DetectsSlipOnASlipperyFloor) {
  MujocoSettings file = robot_file("slippery.xml");
  {
    MujocoPlant within(file, quiet());
    const double range = within.description().limits.max_abs_right_Nm;
    (void)within.step(Torques(range, range), 0.5);
    EXPECT_LT(within.last_peak_slip_mps(), 0.01);
  }
  // The same robot without its actuator range.
  std::string xml = file.model_xml;
  for (std::size_t at = xml.find("ctrllimited=\"true\""); at != std::string::npos;
       at = xml.find("ctrllimited=\"true\"")) {
    xml.replace(at, 18, "ctrllimited=\"false\"");
  }
  file.model_xml = xml;
  MujocoPlant unlimited(file, quiet());
  EXPECT_FALSE(unlimited.torque_limits().active());
  (void)unlimited.step(Torques(0.3, 0.3), 0.5);
  EXPECT_GT(unlimited.last_peak_slip_mps(), 0.05);
}

// A constant linear disturbance accelerates the robot at rest as the catalogue's does; a mass
// event halves the acceleration of the same torques.
TEST(MujocoPlant, DisturbanceAndEventsAct) {
  Robot::Settings pushed = quiet();
  pushed.disturbance.linear.push_back(DisturbanceTerm::constant(0.05));
  MujocoPlant mujoco(robot_file("paper.xml"), pushed);
  (void)mujoco.step(Torques::Zero(), 1.0);
  EXPECT_NEAR(mujoco.state().v_mps, 0.05, 0.005);

  Robot::Settings turned = quiet();
  turned.disturbance.angular.push_back(DisturbanceTerm::constant(0.1));
  MujocoPlant turning(robot_file("paper.xml"), turned);
  (void)turning.step(Torques::Zero(), 1.0);
  EXPECT_NEAR(turning.state().omega_radps, 0.1, 0.01);

  const auto speed_after = [](const Robot::Settings& s) {
    MujocoPlant p(robot_file("paper.xml"), s);
    (void)p.step(Torques(0.003, 0.003), 0.5);
    return p.state().v_mps;
  };
  Robot::Settings heavy = quiet();
  anpc::plant::Parameters doubled =
      anpc::plant::describe_mujoco_robot(robot_file("paper.xml")).parameters;
  doubled.mass_kg *= 2.0;
  heavy.events = {{0.0, doubled}};
  EXPECT_NEAR(speed_after(heavy) / speed_after(quiet()), 0.5, 0.03);
  // An event may not change the wheels.
  Robot::Settings wheels = quiet();
  anpc::plant::Parameters bigger = doubled;
  bigger.wheel_radius_m *= 2.0;
  wheels.events = {{1.0, bigger}};
  EXPECT_THROW(MujocoPlant(robot_file("paper.xml"), wheels), std::invalid_argument);
}

// Each bad file is one message naming the file.
TEST(MujocoPlant, RefusesBadRobotFiles) {
  const MujocoSettings good = robot_file("paper.xml");
  const auto message = [](const MujocoSettings& s) -> std::string {
    try {
      MujocoPlant p(s, quiet());
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  MujocoSettings invalid = good;
  invalid.model_xml = "<mujoco><worldbody><body name='chassis'></worldbody>";
  EXPECT_NE(message(invalid).find("MuJoCo"), std::string::npos) << message(invalid);
  EXPECT_NE(message(invalid).find("paper.xml"), std::string::npos) << message(invalid);

  MujocoSettings no_joint = good;
  no_joint.right_joint = "front_wheel";
  EXPECT_NE(message(no_joint).find("no joint 'front_wheel'"), std::string::npos)
      << message(no_joint);

  MujocoSettings no_body = good;
  no_body.body = "base";
  EXPECT_NE(message(no_body).find("no body 'base'"), std::string::npos) << message(no_body);

  MujocoSettings slide = good;
  slide.model_xml = replaced(good.model_xml, "name=\"left_wheel\" type=\"hinge\"",
                             "name=\"left_wheel\" type=\"slide\"");
  EXPECT_NE(message(slide).find("is not a hinge"), std::string::npos) << message(slide);

  MujocoSettings swapped = good;
  swapped.right_joint = "left_wheel";
  swapped.left_joint = "right_wheel";
  EXPECT_NE(message(swapped).find("at -y"), std::string::npos) << message(swapped);

  MujocoSettings empty = good;
  empty.model_xml.clear();
  EXPECT_NE(message(empty).find("is empty"), std::string::npos) << message(empty);
}

TEST(MujocoPlant, StepAllocatesNothing) {
  Robot::Settings s;
  s.disturbance = Disturbance::paper();
  anpc::plant::Parameters heavy =
      anpc::plant::describe_mujoco_robot(robot_file("paper.xml")).parameters;
  heavy.mass_kg *= 1.5;
  s.events = {{1.2, heavy}};
  MujocoPlant plant(robot_file("paper.xml"), s);
  std::array<Pose, 10> poses{};
  anpc_test::AllocationCounter counter;
  for (int k = 0; k < 6; ++k) (void)plant.step(Torques(0.004, 0.006), 0.5, poses);
  plant.reset({}, 0.0);
  EXPECT_EQ(counter.count(), 0);
  EXPECT_GT(poses.back().x(), 0.0);
}

}  // namespace
