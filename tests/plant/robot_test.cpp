#include "anpc/plant/robot.hpp"

#include <gtest/gtest.h>

#include "anpc_test/eigen_assert.hpp"

namespace {
using anpc::PlantState;
using anpc::Torques;
using anpc::plant::Robot;

TEST(Robot, EqualTorquesFromRestGoStraight) {
  Robot robot({});
  robot.reset(PlantState{0, 0, 0.3, 0, 0});
  const double tau = 0.002;
  for (int k = 0; k < 10; ++k) robot.step(Torques(tau, tau), 0.5);
  const double t = 5.0;
  const double gain = robot.parameters().linear_gain();
  EXPECT_NEAR(robot.state().v_mps, 2 * tau * t * gain, 1e-12);
  const double s = 0.5 * 2 * tau * gain * t * t;
  EXPECT_NEAR(robot.state().x_m, s * std::cos(0.3), 1e-10);
  EXPECT_NEAR(robot.state().y_m, s * std::sin(0.3), 1e-10);
  EXPECT_NEAR(robot.state().theta_rad, 0.3, 1e-15);
}
}  // namespace
