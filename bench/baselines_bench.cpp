// One control step of each classical baseline at the paper's Ts = 0.5 s, on the lemniscate.

#include <benchmark/benchmark.h>

#include <vector>

#include "anpc/control/baselines/kanayama.hpp"
#include "anpc/control/baselines/linear_mpc.hpp"
#include "anpc/trajectory/trajectory.hpp"

namespace {

using namespace anpc;

void run_steps(benchmark::State& state, control::Controller& controller) {
  const trajectory::Lemniscate lemniscate;
  std::vector<Pose> window(static_cast<std::size_t>(controller.horizon()) + 1);
  lemniscate.sample(6.0, 0.5, window);
  control::ControlInput input;
  input.t_s = 6.0;
  input.measured_pose = lemniscate.pose(6.0) + Pose(0.02, -0.03, 0.1);
  input.reference = window;
  control::ControlOutput output;
  controller.reset(input.measured_pose);
  for (auto _ : state) {
    benchmark::DoNotOptimize(controller.step(input, output));
    benchmark::DoNotOptimize(output.tau.data());
    benchmark::ClobberMemory();
  }
}

void BM_KanayamaStep(benchmark::State& state) {
  control::Kanayama controller;
  run_steps(state, controller);
}
BENCHMARK(BM_KanayamaStep);

void BM_LinearMpcStep(benchmark::State& state) {
  control::LinearMpcSettings settings;
  settings.horizon = static_cast<int>(state.range(0));
  control::LinearMpc controller({}, settings);
  run_steps(state, controller);
}
BENCHMARK(BM_LinearMpcStep)->Arg(5)->Arg(10)->Unit(benchmark::kMicrosecond);

// With torque limits that bind, so that the box-constrained QP runs.
void BM_LinearMpcStepLimited(benchmark::State& state) {
  control::LinearMpcSettings settings;
  settings.horizon = static_cast<int>(state.range(0));
  control::ControlContext limited;
  limited.limits = {0.005, 0.005};
  control::LinearMpc controller(limited, settings);
  run_steps(state, controller);
}
BENCHMARK(BM_LinearMpcStepLimited)->Arg(5)->Arg(10)->Unit(benchmark::kMicrosecond);

}  // namespace
