#include "anpc/excitation/prbs.hpp"

#include <cmath>
#include <stdexcept>

namespace anpc::excitation {

void PrbsSettings::validate() const {
  if (!std::isfinite(sample_time_s) || sample_time_s <= 0.0) {
    throw std::invalid_argument("prbs sample_time_s must be a finite positive number");
  }
  if (!offset_Nm.allFinite() || !amplitude_Nm.allFinite() || (amplitude_Nm.array() < 0).any()) {
    throw std::invalid_argument("prbs offset must be finite and amplitude finite and >= 0");
  }
  if (!(switch_probability > 0.0 && switch_probability <= 1.0)) {
    throw std::invalid_argument("prbs switch_probability must be in (0, 1]");
  }
  if (min_hold_samples < 1) throw std::invalid_argument("prbs min_hold_samples must be >= 1");
}

Prbs::Prbs(PrbsSettings settings) : settings_(settings), rng_(settings.seed) {
  settings_.validate();
}

Torques Prbs::value(std::size_t k) {
  while (signs_.size() <= k) {
    Eigen::Vector2i next;
    for (int c = 0; c < 2; ++c) {
      if (signs_.empty()) {
        next[c] = uniform_(rng_) < 0.5 ? -1 : 1;
        held_[c] = 1;
        continue;
      }
      const int previous = signs_.back()[c];
      const bool flip = held_[c] >= settings_.min_hold_samples &&
                        uniform_(rng_) < settings_.switch_probability;
      next[c] = flip ? -previous : previous;
      held_[c] = flip ? 1 : held_[c] + 1;
    }
    signs_.push_back(next);
  }
  const Eigen::Vector2i& s = signs_[k];
  return settings_.offset_Nm + settings_.amplitude_Nm.cwiseProduct(s.cast<double>());
}

Torques Prbs::value_at(double t_s) {
  const double k = std::floor(std::max(0.0, t_s) / settings_.sample_time_s + 1e-9);
  return value(static_cast<std::size_t>(k));
}

}  // namespace anpc::excitation
