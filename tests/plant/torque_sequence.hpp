#pragma once
// Test inputs for the plant: PRBS-like wheel torques that keep the robot's speeds realistic.

#include <cstdint>
#include <cstdlib>
#include <random>
#include <vector>

#include "anpc/core/types.hpp"

namespace anpc_test {

/// Settings of a bounded random binary torque sequence, split into a sum channel
/// (tau_L + tau_R, drives v) and a difference channel (tau_L - tau_R, drives omega).
struct TorqueSequenceSettings {
  double sum_amplitude_Nm = 0.005;  ///< tau_L + tau_R = +/- this
  double diff_amplitude_Nm = 0.1;   ///< tau_L - tau_R = +/- this
  int max_sum_steps = 6;            ///< |running sum of the sum-channel signs| never exceeds this
  int max_diff_steps = 10;          ///< likewise for the difference channel
  std::uint64_t seed = 1;
};

/// A random sign per sample and channel, flipped whenever keeping it would push the running sum
/// of signs past its bound. Under zero-order hold the velocity change of a sample is
/// proportional to its sign, so the bound caps |v| and |omega| (with the paper's parameters and
/// Ts = 0.5 s: 0.117 m/s and 0.221 rad/s per step, plus the disturbance's small integral).
inline std::vector<anpc::Torques> bounded_prbs_torques(int samples,
                                                       const TorqueSequenceSettings& s = {}) {
  std::mt19937_64 rng(s.seed);
  int sum_steps = 0;
  int diff_steps = 0;
  std::vector<anpc::Torques> out;
  out.reserve(static_cast<std::size_t>(samples));
  for (int k = 0; k < samples; ++k) {
    int sum_sign = (rng() & 1U) != 0 ? 1 : -1;
    int diff_sign = (rng() & 1U) != 0 ? 1 : -1;
    if (std::abs(sum_steps + sum_sign) > s.max_sum_steps) sum_sign = -sum_sign;
    if (std::abs(diff_steps + diff_sign) > s.max_diff_steps) diff_sign = -diff_sign;
    sum_steps += sum_sign;
    diff_steps += diff_sign;
    const double sum = s.sum_amplitude_Nm * sum_sign;
    const double diff = s.diff_amplitude_Nm * diff_sign;
    out.emplace_back(0.5 * (sum - diff), 0.5 * (sum + diff));  // (tau_R, tau_L)
  }
  return out;
}

}  // namespace anpc_test
