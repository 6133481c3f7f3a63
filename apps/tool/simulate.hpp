#pragma once
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "anpc/sim/scenario.hpp"
#include "io/csv.hpp"

namespace anpc::tool {

/// simulation.csv's columns: t [s], the pose x, y [m], theta [rad], the speeds v [m/s],
/// omega [rad/s] and the torques applied tau_r, tau_l [N m].
inline constexpr std::array<const char*, 8> kSimulationColumns = {"t", "x",     "y",     "theta",
                                                                  "v", "omega", "tau_r", "tau_l"};

/// The open-loop run of `anpc simulate`, which the tool writes and the Python module returns.
struct Simulation {
  sim::Scenario scenario;  ///< as run: its duration and the excitation's seed set
  std::vector<std::array<double, kSimulationColumns.size()>> rows;  ///< a row per sample
};

/// Runs the scenario's robot open loop from its initial pose under `schedule` (held torques) or,
/// without one, the scenario's PRBS seeded by the scenario's seed. The run lasts the scenario's
/// duration, or the schedule's last time when `duration_from_schedule`.
[[nodiscard]] Simulation run_simulation(sim::Scenario s,
                                        const std::optional<io::TorqueSchedule>& schedule,
                                        bool duration_from_schedule);

}  // namespace anpc::tool
