#pragma once
// Seeded two-channel pseudo-random binary sequence on the wheel torques (fig. 7).

#include <cstdint>
#include <random>
#include <vector>

#include "anpc/core/types.hpp"

namespace anpc::excitation {

struct PrbsSettings {
  double sample_time_s = 0.5;            ///< the PRBS holds each value this long (paper: 0.5 s)
  Torques offset_Nm = Torques::Zero();   ///< mean level per channel (tau_R, tau_L)
  Torques amplitude_Nm{0.0005, 0.0005};  ///< each channel is offset +/- amplitude
  double switch_probability = 0.5;       ///< chance that a channel flips at a PRBS sample
  int min_hold_samples = 1;              ///< a value is held at least this many PRBS samples
  std::uint64_t seed = 1;
  void validate() const;  ///< throws std::invalid_argument
};

/// A random binary signal per channel; value_at(t) is piecewise constant over PRBS samples and
/// the same for the same seed.
class Prbs {
 public:
  explicit Prbs(PrbsSettings settings);
  /// The value over the PRBS sample containing t (t >= 0). Generates lazily; not real-time.
  [[nodiscard]] Torques value_at(double t_s);
  /// The value of PRBS sample k.
  [[nodiscard]] Torques value(std::size_t k);
  [[nodiscard]] const PrbsSettings& settings() const { return settings_; }

 private:
  PrbsSettings settings_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::vector<Eigen::Vector2i> signs_;  // +1 / -1 per channel and PRBS sample
  Eigen::Vector2i held_{0, 0};          // samples the current value has been held
};

}  // namespace anpc::excitation
