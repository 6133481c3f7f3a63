// The disturbance terms' closed-form integrals against numerical quadrature.
#include "anpc/plant/disturbance.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "anpc_test/eigen_assert.hpp"

namespace {
using anpc::plant::Disturbance;
using anpc::plant::DisturbanceTerm;

// Composite Simpson rule of f over [a, b] with n (even) intervals. f is evaluated just inside
// the ends, so that a step at an end counts with its one-sided limit.
double simpson(const std::function<double(double)>& f, double a, double b, int n = 20000) {
  if (b <= a) return 0.0;
  const double h = (b - a) / n;
  const auto inside = [&](double s) {
    return f(std::clamp(s, std::nextafter(a, b), std::nextafter(b, a)));
  };
  double sum = inside(a) + inside(b);
  for (int i = 1; i < n; ++i) sum += (i % 2 == 1 ? 4.0 : 2.0) * inside(a + i * h);
  return sum * h / 3.0;
}

// int_0^t d and int_0^t int_0^s d = int_0^t (t - s) d(s) ds (Cauchy's formula), each split at
// `kink` so that the rule only sees smooth pieces.
double piecewise(const std::function<double(double)>& f, double t, double kink) {
  if (kink <= 0.0 || kink >= t) return simpson(f, 0.0, t);
  return simpson(f, 0.0, kink) + simpson(f, kink, t);
}
double quad_integral(const DisturbanceTerm& term, double t, double kink) {
  return piecewise([&](double s) { return term.value(s); }, t, kink);
}
double quad_double_integral(const DisturbanceTerm& term, double t, double kink) {
  return piecewise([&](double s) { return (t - s) * term.value(s); }, t, kink);
}

struct TermCase {
  const char* name;
  DisturbanceTerm term;
  double kink;  // where the term is not smooth (0: nowhere)
};

TEST(DisturbanceTerm, IntegralsMatchQuadrature) {
  const std::vector<TermCase> cases = {
      {"constant", DisturbanceTerm::constant(0.03), 0.0},
      {"negative constant", DisturbanceTerm::constant(-0.2), 0.0},
      {"step", DisturbanceTerm::step(0.05, 1.3), 1.3},
      {"step at 0", DisturbanceTerm::step(-0.02, 0.0), 0.0},
      {"paper sine", DisturbanceTerm::sine(0.01, 2.0), 0.0},
      {"sine with phase", DisturbanceTerm::sine(0.3, 0.7, 1.1), 0.0},
      {"zero-frequency sine", DisturbanceTerm::sine(0.4, 0.0, 0.5), 0.0},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    for (double t : {0.0, 0.37, 1.3, 2.0, 7.9, 25.0}) {
      SCOPED_TRACE(t);
      const double scale = std::max(1.0, t * t);
      EXPECT_NEAR(c.term.integral(t), quad_integral(c.term, t, c.kink), 1e-12 * scale);
      EXPECT_NEAR(c.term.double_integral(t), quad_double_integral(c.term, t, c.kink),
                  1e-12 * scale);
      // The paired evaluation the plant uses gives the same two numbers.
      EXPECT_NEAR(c.term.integrals(t).x(), c.term.integral(t), 1e-16 * scale);
      EXPECT_NEAR(c.term.integrals(t).y(), c.term.double_integral(t), 1e-16 * scale);
    }
  }
}

TEST(DisturbanceTerm, KnownValues) {
  const auto sine = DisturbanceTerm::sine(0.01, 2.0);
  // d = 0.01 sin 2t, D1 = 0.005 (1 - cos 2t), D2 = 0.005 (t - sin(2t) / 2).
  for (double t : {0.0, 0.5, 1.0, 3.3}) {
    EXPECT_DOUBLE_EQ(sine.value(t), 0.01 * std::sin(2 * t));
    EXPECT_NEAR(sine.integral(t), 0.005 * (1 - std::cos(2 * t)), 1e-17);
    EXPECT_NEAR(sine.double_integral(t), 0.005 * (t - 0.5 * std::sin(2 * t)), 1e-16);
  }
  const auto step = DisturbanceTerm::step(2.0, 1.5);
  EXPECT_EQ(step.value(1.49), 0.0);
  EXPECT_EQ(step.value(1.5), 2.0);
  EXPECT_EQ(step.integral(1.0), 0.0);
  EXPECT_DOUBLE_EQ(step.integral(2.5), 2.0);
  EXPECT_DOUBLE_EQ(step.double_integral(2.5), 1.0);
  const auto constant = DisturbanceTerm::constant(0.5);
  EXPECT_DOUBLE_EQ(constant.integral(4.0), 2.0);
  EXPECT_DOUBLE_EQ(constant.double_integral(4.0), 4.0);
}

TEST(Disturbance, ChannelsSumTheirTerms) {
  Disturbance d;
  d.linear = {DisturbanceTerm::constant(0.1), DisturbanceTerm::sine(0.2, 3.0)};
  d.angular = {DisturbanceTerm::step(-0.3, 1.0)};
  const double t = 2.2;
  EXPECT_MATRIX_NEAR(d.value(t), Eigen::Vector2d(0.1 + 0.2 * std::sin(3 * t), -0.3), 1e-16);
  EXPECT_MATRIX_NEAR(
      d.integral(t),
      Eigen::Vector2d(d.linear[0].integral(t) + d.linear[1].integral(t), -0.3 * (t - 1.0)), 1e-16);
  EXPECT_MATRIX_NEAR(
      d.double_integral(t),
      Eigen::Vector2d(d.linear[0].double_integral(t) + d.linear[1].double_integral(t),
                      -0.15 * (t - 1.0) * (t - 1.0)),
      1e-15);
  EXPECT_TRUE(Disturbance::none().empty());
  EXPECT_FALSE(d.empty());
}

TEST(Disturbance, PaperIsPointZeroOneSinTwoTOnBothChannels) {
  const Disturbance d = Disturbance::paper();
  for (double t : {0.0, 0.4, 1.7, 10.0}) {
    EXPECT_MATRIX_NEAR(d.value(t), Eigen::Vector2d::Constant(0.01 * std::sin(2 * t)), 1e-17);
  }
}

}  // namespace
