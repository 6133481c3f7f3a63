// The CSV readers: a trajectory (t,x,y[,theta]) and a torque schedule (t,tau_r,tau_l).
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
      });
  return 0;
}
