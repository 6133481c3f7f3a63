// The two-channel PRBS excitation: seeding, levels, holding, switching statistics, validation.
#include "anpc/excitation/prbs.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "anpc_test/eigen_assert.hpp"

namespace {
using anpc::Torques;
using anpc::excitation::Prbs;
using anpc::excitation::PrbsSettings;

std::vector<Torques> values(Prbs& prbs, int n) {
  std::vector<Torques> out;
  for (int k = 0; k < n; ++k) out.push_back(prbs.value(k));
  return out;
}

TEST(Prbs, IsSeeded) {
  Prbs a({.seed = 5}), b({.seed = 5}), c({.seed = 6});
  const auto va = values(a, 500), vb = values(b, 500), vc = values(c, 500);
  int differing = 0;
  for (int k = 0; k < 500; ++k) {
    EXPECT_MATRIX_NEAR(va[k], vb[k], 0.0);
    if (va[k] != vc[k]) ++differing;
  }
  EXPECT_GT(differing, 100);
  // Random access gives the same sequence as in-order access.
  Prbs d({.seed = 5});
  const Torques late = d.value(400);
  EXPECT_MATRIX_NEAR(late, va[400], 0.0);
  EXPECT_MATRIX_NEAR(d.value(17), va[17], 0.0);
}

TEST(Prbs, ValuesAreExactlyOffsetPlusOrMinusAmplitude) {
  const PrbsSettings s{
      .offset_Nm = Torques(0.003, -0.001), .amplitude_Nm = Torques(0.002, 0.05), .seed = 9};
  Prbs prbs(s);
  int high[2] = {0, 0};
  constexpr int n = 2000;
  for (int k = 0; k < n; ++k) {
    const Torques v = prbs.value(k);
    for (int c = 0; c < 2; ++c) {
      const bool is_high = v[c] == s.offset_Nm[c] + s.amplitude_Nm[c];
      const bool is_low = v[c] == s.offset_Nm[c] - s.amplitude_Nm[c];
      EXPECT_TRUE(is_high || is_low) << "k = " << k << " channel " << c << " value " << v[c];
      high[c] += is_high ? 1 : 0;
    }
  }
  // Both levels are used, about equally often.
  for (int c = 0; c < 2; ++c) EXPECT_NEAR(high[c] / double(n), 0.5, 0.1);
}

TEST(Prbs, ValueAtHoldsOverTheSampleTime) {
  for (double ts : {0.5, 0.1, 0.3}) {
    SCOPED_TRACE(ts);
    Prbs prbs({.sample_time_s = ts, .seed = 3});
    for (int k = 0; k < 200; ++k) {
      const Torques v = prbs.value(k);
      EXPECT_MATRIX_NEAR(prbs.value_at(k * ts), v, 0.0) << "k = " << k;  // exactly at the start
      EXPECT_MATRIX_NEAR(prbs.value_at((k + 0.5) * ts), v, 0.0);
      EXPECT_MATRIX_NEAR(prbs.value_at((k + 0.999) * ts), v, 0.0);
    }
    EXPECT_MATRIX_NEAR(prbs.value_at(-1.0), prbs.value(0), 0.0);
  }
}

// Lengths of the runs of equal values on one channel, the last (truncated) run left out.
std::vector<int> run_lengths(Prbs& prbs, int n, int channel) {
  std::vector<int> runs;
  int length = 1;
  for (int k = 1; k < n; ++k) {
    if (prbs.value(k)[channel] == prbs.value(k - 1)[channel]) {
      ++length;
    } else {
      runs.push_back(length);
      length = 1;
    }
  }
  return runs;
}

TEST(Prbs, SwitchingFrequencyMatchesTheProbability) {
  constexpr int n = 20000;
  for (double p : {0.5, 0.2, 0.9}) {
    SCOPED_TRACE(p);
    Prbs prbs({.switch_probability = p, .seed = 21});
    for (int c = 0; c < 2; ++c) {
      const auto runs = run_lengths(prbs, n, c);
      const double switches_per_sample = static_cast<double>(runs.size()) / (n - 1);
      // Binomial standard error sqrt(p (1 - p) / n) <= 0.0036; allow 5 of them.
      EXPECT_NEAR(switches_per_sample, p, 0.018) << "channel " << c;
    }
  }
}

TEST(Prbs, MinHoldSamplesIsRespected) {
  constexpr int n = 20000;
  for (int hold : {2, 3, 7}) {
    SCOPED_TRACE(hold);
    const double p = 0.5;
    Prbs prbs({.switch_probability = p, .min_hold_samples = hold, .seed = 4});
    for (int c = 0; c < 2; ++c) {
      const auto runs = run_lengths(prbs, n, c);
      ASSERT_FALSE(runs.empty());
      double total = 0;
      for (int length : runs) {
        EXPECT_GE(length, hold);
        total += length;
      }
      // After the minimum hold a run ends with probability p per sample: mean hold - 1 + 1 / p.
      EXPECT_NEAR(total / static_cast<double>(runs.size()), hold - 1 + 1 / p, 0.15);
    }
  }
}

TEST(Prbs, ChannelsAreIndependent) {
  Prbs prbs({.seed = 8});
  int agree = 0;
  constexpr int n = 4000;
  for (int k = 0; k < n; ++k) {
    const Torques v = prbs.value(k);
    agree += (v[0] > 0) == (v[1] > 0) ? 1 : 0;
  }
  EXPECT_NEAR(agree / double(n), 0.5, 0.05);
}

TEST(Prbs, RejectsBadSettings) {
  const double nan = std::nan("");
  EXPECT_THROW(Prbs({.sample_time_s = 0}), std::invalid_argument);
  EXPECT_THROW(Prbs({.sample_time_s = nan}), std::invalid_argument);
  EXPECT_THROW(Prbs({.sample_time_s = INFINITY}), std::invalid_argument);
  EXPECT_THROW(Prbs({.offset_Nm = Torques(nan, 0)}), std::invalid_argument);
  EXPECT_THROW(Prbs({.amplitude_Nm = Torques(-0.001, 0.001)}), std::invalid_argument);
  EXPECT_THROW(Prbs({.amplitude_Nm = Torques(0.001, INFINITY)}), std::invalid_argument);
  EXPECT_THROW(Prbs({.switch_probability = 0}), std::invalid_argument);
  EXPECT_THROW(Prbs({.switch_probability = 1.5}), std::invalid_argument);
  EXPECT_THROW(Prbs({.switch_probability = nan}), std::invalid_argument);
  EXPECT_THROW(Prbs({.min_hold_samples = 0}), std::invalid_argument);
  EXPECT_NO_THROW(Prbs({.switch_probability = 1.0}));
}

TEST(Prbs, SwitchProbabilityOneAlternates) {
  Prbs prbs({.amplitude_Nm = Torques(1, 1), .switch_probability = 1.0, .min_hold_samples = 2});
  for (int k = 2; k < 50; ++k) {
    EXPECT_EQ(prbs.value(k)[0], -prbs.value(k - 2)[0]);
  }
}

}  // namespace
