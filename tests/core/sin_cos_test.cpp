// sin_cos against the long-double sine and cosine, in units in the last place of the exact
// value: its documented bounds (1.5 ulp for |x| <= 100, 3 for |x| <= 1e5), the quadrants' edges,
// signed zeros, and the C library's results beyond the range it reduces.
#include "anpc/core/sin_cos.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

namespace {

// |value - exact| in units of the last place of the exact value rounded to double.
double ulps(double value, long double exact) {
  const double rounded = static_cast<double>(exact);
  const double magnitude = std::abs(rounded);
  const double ulp = std::nextafter(magnitude, std::numeric_limits<double>::infinity()) - magnitude;
  return static_cast<double>(std::abs(static_cast<long double>(value) - exact)) / ulp;
}

std::vector<double> angles() {
  std::vector<double> out = {0.0, 1e-300, -1e-300, 1e-8, -1e-8, 0.5, -0.5, 1.0, 3.0, 1e5, -1e5};
  // The edges between quadrants (k pi / 4) and the zeros of either function (k pi / 2), and
  // their neighbours, up to a few hundred turns.
  for (int k = -2000; k <= 2000; ++k) {
    const double edge = k * (std::numbers::pi / 4);
    out.push_back(edge);
    out.push_back(std::nextafter(edge, 1e9));
    out.push_back(std::nextafter(edge, -1e9));
  }
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> small(-8.0, 8.0);
  std::uniform_real_distribution<double> large(-1e5, 1e5);
  for (int i = 0; i < 200000; ++i) out.push_back(small(rng));
  for (int i = 0; i < 50000; ++i) out.push_back(large(rng));
  return out;
}

TEST(SinCos, WithinItsBoundOfTheExactValues) {
  for (const double x : angles()) {
    const anpc::SinCos r = anpc::sin_cos(x);
    const long double lx = x;
    const double bound = std::abs(x) <= 100.0 ? 1.5 : 3.0;
    ASSERT_LE(ulps(r.sin, std::sin(lx)), bound) << "sin at " << x;
    ASSERT_LE(ulps(r.cos, std::cos(lx)), bound) << "cos at " << x;
  }
}

TEST(SinCos, KeepsTheSignOfZeroAndTheExactValuesAtZero) {
  const anpc::SinCos zero = anpc::sin_cos(0.0);
  EXPECT_EQ(zero.sin, 0.0);
  EXPECT_FALSE(std::signbit(zero.sin));
  EXPECT_EQ(zero.cos, 1.0);
  const anpc::SinCos negative_zero = anpc::sin_cos(-0.0);
  EXPECT_EQ(negative_zero.sin, 0.0);
  EXPECT_TRUE(std::signbit(negative_zero.sin));
  EXPECT_EQ(negative_zero.cos, 1.0);
}

TEST(SinCos, LeavesLargeAndNonFiniteAnglesToTheCLibrary) {
  for (const double x : {1e5 * (1 + 1e-15), -2e5, 1e300, -1e300}) {
    const anpc::SinCos r = anpc::sin_cos(x);
    EXPECT_EQ(r.sin, std::sin(x)) << x;
    EXPECT_EQ(r.cos, std::cos(x)) << x;
  }
  for (const double x :
       {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
        std::numeric_limits<double>::quiet_NaN()}) {
    const anpc::SinCos r = anpc::sin_cos(x);
    EXPECT_TRUE(std::isnan(r.sin)) << x;
    EXPECT_TRUE(std::isnan(r.cos)) << x;
  }
}

}  // namespace
