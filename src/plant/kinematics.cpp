#include "anpc/plant/kinematics.hpp"

#include <array>
#include <cmath>
#include <cstddef>

namespace anpc::plant {

namespace {

// The coefficients of sin(a) / a = sum_k c_k a^(2k), c_k = (-1)^k / (2k+1)!, k = 0..7, and of its
// derivative, sum_k d_k a^(2k-1) with d_k = 2k c_k, k = 1..8: each a quotient of exact integers
// (17! < 2^53), so rounded once.
constexpr std::array<double, 9> series_coefficients(bool derivative) {
  std::array<double, 9> c{};
  double factorial = 1.0;
  for (int k = 0; k <= 8; ++k) {
    if (k > 0) factorial *= (2.0 * k) * (2.0 * k + 1.0);
    const double sign = k % 2 == 1 ? -1.0 : 1.0;
    c[static_cast<std::size_t>(k)] = (derivative ? sign * 2.0 * k : sign) / factorial;
  }
  return c;
}
constexpr std::array<double, 9> kChord = series_coefficients(false);
constexpr std::array<double, 9> kChordDerivative = series_coefficients(true);

// The series by Horner's rule in x = a^2, from the smallest term. Below kArcSeriesBelow = 0.5 the
// first term left out is under 5e-20 of the sum (a^16 / 17!, resp. 18 a^17 / 19!).
double chord_series(double a) noexcept {
  const double x = a * a;
  double sum = kChord[7];
  for (std::size_t k = 7; k-- > 0;) sum = sum * x + kChord[k];
  return sum;
}
double chord_derivative_series(double a) noexcept {
  const double x = a * a;
  double sum = kChordDerivative[8];
  for (std::size_t k = 8; k-- > 1;) sum = sum * x + kChordDerivative[k];
  return a * sum;
}

}  // namespace

double chord_per_arc(double a) noexcept {
  if (std::abs(a) < kArcSeriesBelow) return chord_series(a);
  return std::sin(a) / a;
}

double chord_per_arc_derivative(double a) noexcept {
  if (std::abs(a) < kArcSeriesBelow) return chord_derivative_series(a);
  return (a * std::cos(a) - std::sin(a)) / (a * a);
}

double arc_per_chord(double a) noexcept {
  if (std::abs(a) < kArcSeriesBelow) return 1.0 / chord_series(a);
  return a / std::sin(a);
}

void AngleSequence::start(double angle) noexcept {
  angle_ = angle;
  cos_ = std::cos(angle);
  sin_ = std::sin(angle);
}

void AngleSequence::advance(double angle) noexcept {
  const double d = angle - angle_;
  if (!(std::abs(d) < kArcSeriesBelow)) {
    start(angle);
    return;
  }
  const double sin_d = d * chord_series(d);
  const double half_chord = d * chord_series(0.5 * d);  // 2 sin(d / 2)
  const double cos_d = 1.0 - 0.5 * half_chord * half_chord;
  const double c = cos_ * cos_d - sin_ * sin_d;
  sin_ = sin_ * cos_d + cos_ * sin_d;
  cos_ = c;
  angle_ = angle;
}

Eigen::Vector2d arc_velocity(const Pose& from, const Pose& to, double ts_s) noexcept {
  const double dtheta = wrap_angle(to.z() - from.z());
  const double mid = from.z() + 0.5 * dtheta;
  const double along = std::cos(mid) * (to.x() - from.x()) + std::sin(mid) * (to.y() - from.y());
  return {along * arc_per_chord(0.5 * dtheta) / ts_s, dtheta / ts_s};
}

Torques torques_for_accelerations(const Parameters& p,
                                  const Eigen::Vector2d& accelerations) noexcept {
  const double sum = accelerations.x() / p.linear_gain();    // tau_R + tau_L
  const double diff = accelerations.y() / p.angular_gain();  // tau_L - tau_R
  return {0.5 * (sum - diff), 0.5 * (sum + diff)};
}

Eigen::Vector2d accelerations_for_torques(const Parameters& p, const Torques& tau) noexcept {
  return {p.linear_gain() * (tau.x() + tau.y()), p.angular_gain() * (tau.y() - tau.x())};
}

Eigen::Vector3d arc_increment(const Pose& pose, const Pose& next) noexcept {
  const double dtheta = wrap_angle(next.z() - pose.z());
  const double dx = next.x() - pose.x(), dy = next.y() - pose.y();
  const double phi = pose.z() + 0.5 * dtheta;
  const double c = std::cos(phi), s = std::sin(phi);
  return {(c * dx + s * dy) / chord_per_arc(0.5 * dtheta), -s * dx + c * dy, dtheta};
}

}  // namespace anpc::plant
