#include "tool/simulate.hpp"

#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "anpc/excitation/prbs.hpp"
#include "anpc/plant/plants.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "tool/common.hpp"
#include "tool/run_record.hpp"

namespace anpc::tool {

Simulation run_simulation(sim::Scenario s, const std::optional<io::TorqueSchedule>& schedule,
                          bool duration_from_schedule) {
  const auto reference = load_trajectory(s);
  double duration = sim::duration(s, *reference);
  if (schedule && duration_from_schedule) duration = schedule->t_s.back();
  sim::require_sample_count(duration, s.sample_time_s);
  s.duration_s = duration;
  const Pose q0 = sim::initial_pose(s, *reference);
  s.excitation.seed = s.seed;

  const std::unique_ptr<plant::Plant> plant = plant::make_plant(s.robot, s.engine);
  plant::Plant& robot = *plant;
  robot.reset({q0.x(), q0.y(), q0.z(), 0.0, 0.0});
  excitation::Prbs excitation(s.excitation);
  const double ts = s.sample_time_s;
  const auto steps = static_cast<long>(std::llround(duration / ts));
  Simulation out;
  out.rows.reserve(static_cast<std::size_t>(steps) + 1);
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * ts;
    const PlantState state = robot.state();
    const Torques command = schedule ? schedule->at(t) : excitation.value_at(t);
    // The last row shows the torque that would be applied next; it is not integrated.
    const Torques applied =
        k < steps ? robot.step(command, ts) : robot.torque_limits().clamp(command);
    out.rows.push_back({t, state.x_m, state.y_m, state.theta_rad, state.v_mps, state.omega_radps,
                        applied.x(), applied.y()});
  }
  out.scenario = std::move(s);
  return out;
}

}  // namespace anpc::tool
