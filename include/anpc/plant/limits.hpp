#pragma once
// The torque limit of a robot's wheels.

#include <limits>

#include "anpc/core/types.hpp"

namespace anpc::plant {

/// Symmetric saturation of each wheel's torque [N m]; infinite means no limit.
struct TorqueLimits {
  double max_abs_right_Nm = std::numeric_limits<double>::infinity();
  double max_abs_left_Nm = std::numeric_limits<double>::infinity();

  [[nodiscard]] bool active() const {
    return max_abs_right_Nm < std::numeric_limits<double>::infinity() ||
           max_abs_left_Nm < std::numeric_limits<double>::infinity();
  }
  [[nodiscard]] Torques clamp(const Torques& tau) const;
  /// The tighter of the two limits on each wheel.
  [[nodiscard]] TorqueLimits tightest(const TorqueLimits& other) const {
    return {max_abs_right_Nm < other.max_abs_right_Nm ? max_abs_right_Nm : other.max_abs_right_Nm,
            max_abs_left_Nm < other.max_abs_left_Nm ? max_abs_left_Nm : other.max_abs_left_Nm};
  }
  void validate() const;
  friend bool operator==(const TorqueLimits&, const TorqueLimits&) = default;
};

}  // namespace anpc::plant
