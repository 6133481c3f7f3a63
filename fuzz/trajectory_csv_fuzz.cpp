// The CSV readers: a trajectory (t,x,y[,theta]), a torque schedule (t,tau_r,tau_l) and a
// robot's log (t,tau_r,tau_l,x,y,theta[,wheel speeds]).
#include "fuzz_input.hpp"
#include "io/csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  anpc_fuzz::read_input(
      data, size, ".csv",
      [](const std::string& file) {
        const anpc::trajectory::Sampled reference = anpc::io::read_trajectory_file(file);
        (void)reference.pose(0.5 * reference.lap_s());
      },
      [](const std::string& file) {
        const anpc::io::TorqueSchedule schedule = anpc::io::read_torque_file(file);
        (void)schedule.at(schedule.t_s.back());
      },
      [](const std::string& file) {
        const anpc::io::PoseLog log = anpc::io::read_log_file(file);
        (void)log.pose.back();
      });
  return 0;
}
