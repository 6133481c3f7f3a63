// wrap_angle against its definition, remainder(a, 2 pi) moved from -pi to pi, bit for bit: the
// shortcut for angles already inside (-pi, pi] must not change a single result.
#include "anpc/core/types.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace {

double wrap_by_remainder(double a) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  a = std::remainder(a, two_pi);
  return a <= -std::numbers::pi ? a + two_pi : a;
}

TEST(WrapAngle, IsRemainderByTwoPiBitForBit) {
  constexpr double pi = std::numbers::pi;
  std::vector<double> angles = {0.0,     -0.0,   pi,      -pi,    2 * pi,
                                -2 * pi, 3 * pi, -3 * pi, 1e-300, 1e300};
  for (const double edge : {pi, -pi, 2 * pi, -2 * pi}) {
    angles.push_back(std::nextafter(edge, 0.0));
    angles.push_back(std::nextafter(edge, 2 * edge));
  }
  for (int i = -2000; i <= 2000; ++i) angles.push_back(i * 0.0123456789);
  for (const double a : angles) {
    const double wrapped = anpc::wrap_angle(a);
    EXPECT_EQ(wrapped, wrap_by_remainder(a)) << a;
    EXPECT_EQ(std::signbit(wrapped), std::signbit(wrap_by_remainder(a))) << a;
    EXPECT_GT(wrapped, -pi) << a;
    EXPECT_LE(wrapped, pi) << a;
  }
  EXPECT_TRUE(std::isnan(anpc::wrap_angle(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_TRUE(std::isnan(anpc::wrap_angle(std::numeric_limits<double>::infinity())));
}

}  // namespace
