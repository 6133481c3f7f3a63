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

// The same sample with a given panel count, to show what accuracy costs (error ~ panels^-8).
void BM_PlantStepPanels(benchmark::State& state) {
  anpc::plant::Robot::Settings settings;
  settings.disturbance = anpc::plant::Disturbance::paper();
  settings.panels_per_sample = static_cast<int>(state.range(0));
  anpc::plant::Robot robot(settings);
  robot.reset({0.75, -0.25, 1.57, 0.05, 0.0});
  const anpc::Torques tau(0.001, 0.0012);
  for (auto _ : state) {
    robot.step(tau, 0.5);
    benchmark::DoNotOptimize(robot.state());
    if (robot.time_s() > 1000) robot.reset({0.75, -0.25, 1.57, 0.05, 0.0});
  }
}
BENCHMARK(BM_PlantStepPanels)->Arg(1)->Arg(2)->Arg(4)->Arg(8);

// Without disturbance the closed form needs no trigonometry beyond the heading's.
void BM_PlantStepUndisturbed(benchmark::State& state) {
  anpc::plant::Robot robot({});
  robot.reset({0.75, -0.25, 1.57, 0.05, 0.0});
  const anpc::Torques tau(0.001, 0.0012);
  for (auto _ : state) {
    robot.step(tau, 0.5);
    benchmark::DoNotOptimize(robot.state());
    if (robot.time_s() > 1000) robot.reset({0.75, -0.25, 1.57, 0.05, 0.0});
  }
}
BENCHMARK(BM_PlantStepUndisturbed);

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
