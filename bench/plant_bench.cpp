// Benchmarks of the plant and the trajectories.
#include <benchmark/benchmark.h>

#include "anpc/plant/robot.hpp"
#include "anpc/trajectory/trajectory.hpp"

namespace {

// One 0.5 s sample of the plant at the default accuracy, with the paper's disturbance.
void BM_PlantStep(benchmark::State& state) {
  anpc::plant::Robot::Settings settings;
  settings.disturbance = anpc::plant::Disturbance::paper();
  anpc::plant::Robot robot(settings);
  robot.reset({0.75, -0.25, 1.57, 0.05, 0.0});
  const anpc::Torques tau(0.001, 0.0012);
  for (auto _ : state) {
    robot.step(tau, 0.5);
    benchmark::DoNotOptimize(robot.state());
    if (robot.time_s() > 1000) robot.reset({0.75, -0.25, 1.57, 0.05, 0.0});
  }
}
BENCHMARK(BM_PlantStep);

void BM_LemniscatePose(benchmark::State& state) {
  const anpc::trajectory::Lemniscate lemniscate;
  double t = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(lemniscate.pose(t));
    t += 0.5;
  }
}
BENCHMARK(BM_LemniscatePose);

}  // namespace
