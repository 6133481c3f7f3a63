#include "anpc/plant/disturbance.hpp"

#include <algorithm>
#include <cmath>

namespace anpc::plant {

double DisturbanceTerm::value(double t) const {
  switch (kind) {
    case Kind::Constant:
      return amplitude;
    case Kind::Step:
      return t >= start_s ? amplitude : 0.0;
    case Kind::Sine:
      return amplitude * std::sin(frequency_radps * t + phase_rad);
  }
  return 0.0;
}

double DisturbanceTerm::integral(double t) const {
  switch (kind) {
    case Kind::Constant:
      return amplitude * t;
    case Kind::Step:
      return amplitude * std::max(0.0, t - start_s);
    case Kind::Sine: {
      const double w = frequency_radps;
      if (w == 0.0) return amplitude * std::sin(phase_rad) * t;
      return -amplitude / w * (std::cos(w * t + phase_rad) - std::cos(phase_rad));
    }
  }
  return 0.0;
}

double DisturbanceTerm::double_integral(double t) const {
  switch (kind) {
    case Kind::Constant:
      return 0.5 * amplitude * t * t;
    case Kind::Step: {
      const double d = std::max(0.0, t - start_s);
      return 0.5 * amplitude * d * d;
    }
    case Kind::Sine: {
      const double w = frequency_radps;
      if (w == 0.0) return 0.5 * amplitude * std::sin(phase_rad) * t * t;
      return -amplitude / w *
             ((std::sin(w * t + phase_rad) - std::sin(phase_rad)) / w - t * std::cos(phase_rad));
    }
  }
  return 0.0;
}

Eigen::Vector2d DisturbanceTerm::integrals(double t) const {
  if (kind != Kind::Sine || frequency_radps == 0.0) return {integral(t), double_integral(t)};
  const double w = frequency_radps;
  const double s = std::sin(w * t + phase_rad);
  const double c = std::cos(w * t + phase_rad);
  const double c0 = std::cos(phase_rad);
  return {-amplitude / w * (c - c0), -amplitude / w * ((s - std::sin(phase_rad)) / w - t * c0)};
}

namespace {
template <typename F>
Eigen::Vector2d sum_channels(const Disturbance& d, F&& f) {
  Eigen::Vector2d out = Eigen::Vector2d::Zero();
  for (const auto& term : d.linear) out.x() += f(term);
  for (const auto& term : d.angular) out.y() += f(term);
  return out;
}
}  // namespace

Eigen::Vector2d Disturbance::value(double t) const {
  return sum_channels(*this, [t](const DisturbanceTerm& term) { return term.value(t); });
}
Eigen::Vector2d Disturbance::integral(double t) const {
  return sum_channels(*this, [t](const DisturbanceTerm& term) { return term.integral(t); });
}
Eigen::Vector2d Disturbance::double_integral(double t) const {
  return sum_channels(*this, [t](const DisturbanceTerm& term) { return term.double_integral(t); });
}

}  // namespace anpc::plant
