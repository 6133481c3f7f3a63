#pragma once
// The sine and cosine of one angle together, for the compositions inside the prediction horizon
// (ident/model.cpp's next_pose, the controller's speed rows): the predictions of a control step
// spend a tenth of it in the C library's sincos (docs/performance.md, "Changes, each measured").

#include <cmath>
#include <cstdint>

namespace anpc {

struct SinCos {
  double sin;
  double cos;
};

/// sin(x) and cos(x), within 1.5 units in the last place of the exact values for |x| <= 100 and
/// 3 for |x| <= 1e5 (tests/core/sin_cos_test.cpp; the worst of 16 million random angles: 1.48
/// and 2.32); larger or non-finite angles go to std::sin and std::cos, which are within 1.
///
/// x = k pi/2 + r with |r| <= pi/4: k by rounding x 2/pi to the nearest integer, r by
/// subtracting k pi/2 in three parts (the first two of 33 bits, so that k times each is exact
/// while |k| < 2^20), then the Taylor series of sin r to r^15 and cos r to r^16 (their first
/// omitted terms are below 5e-17 at |r| = pi/4) and the quadrant k mod 4.
[[nodiscard]] inline SinCos sin_cos(double x) noexcept {
  if (!(std::abs(x) <= 1e5)) return {std::sin(x), std::cos(x)};
  if (x == 0.0) return {x, 1.0};  // keeps the sign of zero
  constexpr double two_over_pi = 0.6366197723675814;
  constexpr double half_pi_1 = 1.5707963267341256;  // pi/2 = half_pi_1 + half_pi_2 + half_pi_3
  constexpr double half_pi_2 = 6.077100506303966e-11;
  constexpr double half_pi_3 = 2.0222662487959506e-21;
  // Adding and subtracting 1.5 2^52 rounds to the nearest integer (round-to-nearest mode).
  constexpr double round_shift = 6755399441055744.0;
  const double k = (x * two_over_pi + round_shift) - round_shift;
  const double r = ((x - k * half_pi_1) - k * half_pi_2) - k * half_pi_3;
  const double r2 = r * r;
  // Horner in r^2 with the coefficients (-1)^j / (2j + 1)! and (-1)^j / (2j)!.
  double ps = -1.0 / 1307674368000.0;
  ps = ps * r2 + 1.0 / 6227020800.0;
  ps = ps * r2 - 1.0 / 39916800.0;
  ps = ps * r2 + 1.0 / 362880.0;
  ps = ps * r2 - 1.0 / 5040.0;
  ps = ps * r2 + 1.0 / 120.0;
  ps = ps * r2 - 1.0 / 6.0;
  const double s = r + r * r2 * ps;
  double pc = 1.0 / 20922789888000.0;
  pc = pc * r2 - 1.0 / 87178291200.0;
  pc = pc * r2 + 1.0 / 479001600.0;
  pc = pc * r2 - 1.0 / 3628800.0;
  pc = pc * r2 + 1.0 / 40320.0;
  pc = pc * r2 - 1.0 / 720.0;
  pc = pc * r2 + 1.0 / 24.0;
  // 1 - r^2 / 2 with its rounding error carried (it loses up to a bit at |r| = pi/4).
  const double half_r2 = 0.5 * r2;
  const double head = 1.0 - half_r2;
  const double c = head + (((1.0 - head) - half_r2) + r2 * r2 * pc);
  switch (static_cast<std::int64_t>(k) & 3) {
    case 0:
      return {s, c};
    case 1:
      return {c, -s};
    case 2:
      return {-s, -c};
    default:
      return {-c, s};
  }
}

}  // namespace anpc
