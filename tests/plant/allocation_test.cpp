// The plant's real-time calls allocate nothing after construction.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "anpc/plant/robot.hpp"
#include "anpc/plant/sensor.hpp"
#include "anpc_test/allocation_counter.hpp"

namespace {
using anpc::Pose;
using anpc::Torques;
using anpc::plant::Disturbance;
using anpc::plant::DisturbanceTerm;
using anpc::plant::Robot;

TEST(Allocation, CounterSeesAllocations) {
  anpc_test::AllocationCounter counter;
  std::vector<int> v(10, 1);
  const long seen = counter.count();
  EXPECT_GE(seen, 1);
  EXPECT_EQ(v[9], 1);
}

TEST(Allocation, RobotStepAllocatesNothing) {
  Robot::Settings s;
  s.disturbance = Disturbance::paper();
  s.disturbance.linear.push_back(DisturbanceTerm::step(0.01, 3.3));
  s.limits = {0.05, 0.05};
  anpc::plant::Parameters heavy;
  heavy.mass_kg = 1.3;
  s.events = {{2.25, heavy}, {4.0, {}}};
  s.panels_per_sample = 4;
  Robot robot(s);
  std::array<Pose, 4> poses{};
  anpc_test::AllocationCounter counter;
  for (int k = 0; k < 20; ++k) {
    robot.step(Torques(0.01 * (k % 3), -0.02), 0.5);
    robot.step(Torques(0.1, 0.001), 0.5, poses);
  }
  robot.reset({}, 1.0);
  EXPECT_EQ(counter.count(), 0);
}

// With friction (wheels stopping and breaking away), a motor lag and unequal radii, and events.
TEST(Allocation, RobotStepWithADrivetrainAllocatesNothing) {
  Robot::Settings s;
  s.disturbance = Disturbance::paper();
  anpc::plant::Parameters heavy;
  heavy.mass_kg = 1.3;
  s.events = {{2.25, heavy}};
  s.drivetrain.right = s.drivetrain.left = {5e-4, 1e-3};
  s.drivetrain.actuator_time_constant_s = 0.05;
  s.drivetrain.wheel_radius_right_m = 0.034;
  Robot robot(s);
  std::array<Pose, 2> poses{};
  anpc_test::AllocationCounter counter;
  for (int k = 0; k < 20; ++k) {
    robot.step(Torques(0.004 * (k % 3), 0.003), 0.5);
    robot.step(Torques::Zero(), 0.5, poses);
  }
  robot.reset({}, 1.0);
  EXPECT_EQ(counter.count(), 0);
}

TEST(Allocation, SensorMeasureAllocatesNothing) {
  anpc::plant::PoseSensor sensor(
      {.noise_std_position_m = 0.01, .noise_std_heading_rad = 0.01, .delay_samples = 3});
  anpc_test::AllocationCounter counter;
  double sum = 0.0;
  for (int k = 0; k < 100; ++k) sum += sensor.measure(Pose(k, 0, 0)).sum();
  sensor.reset(Pose::Zero());
  EXPECT_EQ(counter.count(), 0);
  EXPECT_NE(sum, 0.0);
}

}  // namespace
