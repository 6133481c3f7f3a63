#pragma once
// The paper's reported mean-square errors (section IV; docs/paper-notes.md sec. 8), for
// side-by-side tables.

#include <optional>
#include <string>

#include "anpc/core/types.hpp"

namespace anpc::tool {

/// (e_x, e_y, e_theta) MSE the paper reports for "lemniscate" or "square" at N = 1 or 5.
[[nodiscard]] inline std::optional<Pose> paper_mse(const std::string& scenario, int horizon) {
  if (scenario == "lemniscate" && horizon == 1) return Pose(0.0021, 0.0028, 0.0577);
  if (scenario == "lemniscate" && horizon == 5) return Pose(0.0012, 0.0017, 0.0387);
  if (scenario == "square" && horizon == 1) return Pose(0.0013, 0.0020, 0.0367);
  if (scenario == "square" && horizon == 5) return Pose(0.0007, 0.0018, 0.027);
  return std::nullopt;
}

}  // namespace anpc::tool
