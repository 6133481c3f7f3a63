#pragma once
// How many previous torques the increment form needs, read from the data (model-order selection
// of system identification). Without disturbance the arc length and heading change over a sample
// are linear in the previous increment and the present and previous torques (model.hpp), so a
// linear model of each history H predicts them exactly when H is enough, and a state the
// history leaves out (a motor lag: the torque the motors still apply from the command before
// the last) shows as a residual that the next H removes. The choice is the smallest H whose
// next one does not cut the validation residual of some output to under kTorqueHistoryGain of
// itself; a residual below kTorqueHistoryFloor of its output's spread counts as the floor (so
// that rounding on exact data, or a part the linear model cannot explain, does not decide).

#include <Eigen/Core>
#include <array>

#include "anpc/ident/model.hpp"
#include "anpc/ident/rollout.hpp"

namespace anpc::ident {

inline constexpr double kTorqueHistoryGain = 0.5;
inline constexpr double kTorqueHistoryFloor = 1e-4;

struct TorqueHistoryChoice {
  int torque_history = 1;
  /// Validation RMS of each output of the linear model with H = h + 1, raw units [3 each].
  std::array<Eigen::Vector3d, kMaxTorqueHistory> residual_rms{};
};

/// The increment form's torque history for these data (both in the increment form's arrays,
/// prepare()); 1, with no residuals, when a set is too short for the longest history's linear
/// model (under 32 training or 18 validation samples).
[[nodiscard]] TorqueHistoryChoice choose_torque_history(const PreparedSet& training,
                                                        const PreparedSet& validation);

}  // namespace anpc::ident
