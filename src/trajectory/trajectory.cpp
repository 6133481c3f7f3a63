#include "anpc/trajectory/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace anpc::trajectory {

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kHeadingTableSize = 4096;

// The representative of `angle` + 2 pi k closest to `guess`.
double nearest_branch(double angle, double guess) {
  return angle + kTwoPi * std::round((guess - angle) / kTwoPi);
}

void require_finite_positive(double v, const char* what) {
  if (!std::isfinite(v) || v <= 0.0) {
    throw std::invalid_argument(std::string(what) + " must be a finite positive number");
  }
}
}  // namespace

void Trajectory::sample(double t0_s, double ts_s, std::span<Pose> out) const {
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = pose(t0_s + static_cast<double>(i) * ts_s);
}

void Trajectory::sample_window(long first, double ts_s, std::span<Pose> out) const {
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = pose(static_cast<double>(first + static_cast<long>(i)) * ts_s);
  }
}

void PeriodicCurve::build_heading_table() {
  heading_table_.resize(kHeadingTableSize + 1);
  const double dt = period_s_ / kHeadingTableSize;
  double previous = 0.0;
  for (int i = 0; i <= kHeadingTableSize; ++i) {
    const Eigen::Vector2d v = velocity(i * dt);
    const double a = std::atan2(v.y(), v.x());
    previous = i == 0 ? a : nearest_branch(a, previous);
    heading_table_[i] = previous;
  }
  winding_rad_ = heading_table_.back() - heading_table_.front();
}

Pose PeriodicCurve::pose(double t_s) const {
  const double laps = std::floor(t_s / period_s_);
  const double u = (t_s - laps * period_s_) / period_s_ * kHeadingTableSize;
  const int i = std::clamp(static_cast<int>(u), 0, kHeadingTableSize - 1);
  const double frac = u - i;
  const double guess =
      heading_table_[i] + frac * (heading_table_[i + 1] - heading_table_[i]) + laps * winding_rad_;
  const Eigen::Vector2d p = position(t_s);
  const Eigen::Vector2d v = velocity(t_s);
  return {p.x(), p.y(), nearest_branch(std::atan2(v.y(), v.x()), guess)};
}

Lemniscate::Lemniscate(Settings s) : PeriodicCurve(s.period_s), s_(s) {
  require_finite_positive(s.period_s, "lemniscate period_s");
  build_heading_table();
}

Eigen::Vector2d Lemniscate::position(double t) const {
  const double w = kTwoPi / s_.period_s;
  return {s_.center_x_m + s_.amplitude_x_m * std::sin(w * t),
          s_.center_y_m + s_.amplitude_y_m * std::sin(2.0 * w * t)};
}

Eigen::Vector2d Lemniscate::velocity(double t) const {
  const double w = kTwoPi / s_.period_s;
  return {s_.amplitude_x_m * w * std::cos(w * t),
          s_.amplitude_y_m * 2.0 * w * std::cos(2.0 * w * t)};
}

Circle::Circle(Settings s) : PeriodicCurve(s.period_s), s_(s) {
  require_finite_positive(s.period_s, "circle period_s");
  require_finite_positive(s.radius_m, "circle radius_m");
  build_heading_table();
}

Eigen::Vector2d Circle::position(double t) const {
  const double a = s_.phase_rad + kTwoPi * t / s_.period_s;
  return {s_.center_x_m + s_.radius_m * std::cos(a), s_.center_y_m + s_.radius_m * std::sin(a)};
}

Eigen::Vector2d Circle::velocity(double t) const {
  const double w = kTwoPi / s_.period_s;
  const double a = s_.phase_rad + w * t;
  return {-s_.radius_m * w * std::sin(a), s_.radius_m * w * std::cos(a)};
}

Square::Square(Settings s) : s_(s) {
  require_finite_positive(s.side_m, "square side_m");
  require_finite_positive(s.speed_mps, "square speed_mps");
}

Pose Square::pose(double t_s) const {
  const double distance = std::max(0.0, t_s) * s_.speed_mps;
  const double side_index = std::floor(distance / s_.side_m);
  const double along = distance - side_index * s_.side_m;
  const int side = static_cast<int>(std::fmod(side_index, 4.0));
  static constexpr double corner[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  static constexpr double direction[4][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  return {s_.origin_x_m + s_.side_m * corner[side][0] + along * direction[side][0],
          s_.origin_y_m + s_.side_m * corner[side][1] + along * direction[side][1],
          side_index * kPi / 2.0};
}

Line::Line(Settings s) : s_(s) {
  require_finite_positive(s.speed_mps, "line speed_mps");
  require_finite_positive(s.length_m, "line length_m");
}

Pose Line::pose(double t_s) const {
  const double d = s_.speed_mps * t_s;
  return {s_.start_x_m + d * std::cos(s_.heading_rad), s_.start_y_m + d * std::sin(s_.heading_rad),
          s_.heading_rad};
}

Sampled::Sampled(std::vector<double> t_s, std::vector<double> x_m, std::vector<double> y_m,
                 std::vector<double> theta_rad, std::string name)
    : t_(std::move(t_s)),
      x_(std::move(x_m)),
      y_(std::move(y_m)),
      theta_(std::move(theta_rad)),
      name_(std::move(name)) {
  const std::size_t n = t_.size();
  if (n < 2) throw std::invalid_argument("a sampled trajectory needs at least two samples");
  if (x_.size() != n || y_.size() != n || (!theta_.empty() && theta_.size() != n)) {
    throw std::invalid_argument("sampled trajectory columns have different lengths");
  }
  for (std::size_t i = 0; i < n; ++i) {
    const bool finite = std::isfinite(t_[i]) && std::isfinite(x_[i]) && std::isfinite(y_[i]) &&
                        (theta_.empty() || std::isfinite(theta_[i]));
    if (!finite) {
      throw std::invalid_argument("sample " + std::to_string(i + 1) + " has a non-finite value");
    }
    if (i > 0 && !(t_[i] > t_[i - 1])) {
      throw std::invalid_argument("time is not strictly increasing at sample " +
                                  std::to_string(i + 1));
    }
  }
  if (theta_.empty()) {
    // Heading of the path: central differences inside, one-sided at the ends; a sample where the
    // path does not move keeps the previous heading.
    theta_.resize(n);
    double previous = 0.0;
    bool have_previous = false;
    std::size_t first_found = n;  // samples before the first movement take the first heading
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t lo = i == 0 ? 0 : i - 1;
      const std::size_t hi = i + 1 == n ? n - 1 : i + 1;
      const double dx = x_[hi] - x_[lo];
      const double dy = y_[hi] - y_[lo];
      double heading = previous;
      if (std::hypot(dx, dy) > 1e-12) {
        heading = std::atan2(dy, dx);
        if (have_previous) heading = nearest_branch(heading, previous);
        if (!have_previous) first_found = i;
        have_previous = true;
      }
      theta_[i] = heading;
      previous = heading;
    }
    if (first_found < n)
      std::fill(theta_.begin(), theta_.begin() + first_found, theta_[first_found]);
  } else {
    for (std::size_t i = 1; i < n; ++i) theta_[i] = nearest_branch(theta_[i], theta_[i - 1]);
  }
}

Pose Sampled::pose(double t_s) const {
  if (t_s <= t_.front()) return {x_.front(), y_.front(), theta_.front()};
  if (t_s >= t_.back()) return {x_.back(), y_.back(), theta_.back()};
  const auto it = std::upper_bound(t_.begin(), t_.end(), t_s);
  const std::size_t i = static_cast<std::size_t>(it - t_.begin()) - 1;
  const double f = (t_s - t_[i]) / (t_[i + 1] - t_[i]);
  return {x_[i] + f * (x_[i + 1] - x_[i]), y_[i] + f * (y_[i + 1] - y_[i]),
          theta_[i] + f * (theta_[i + 1] - theta_[i])};
}

}  // namespace anpc::trajectory
