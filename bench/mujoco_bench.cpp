// What the MuJoCo plant costs beyond MuJoCo's own mj_step (docs/mujoco.md, "Cost"): MuJoCo's
// steps for one 0.5 s sample of configs/robots/paper.xml alone, the plant's sample (the same
// steps with the disturbance, the slip measurement and the state), and a whole closed-loop sample
// (sensor, controller, plant) of the paper's lemniscate. Each reports its time per sample.
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <array>
#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

#include "anpc/plant/mujoco_plant.hpp"
#include "anpc/recipe/controller_spec.hpp"
#include "anpc/recipe/run.hpp"
#include "anpc/sim/closed_loop.hpp"
#include "anpc/sim/scenario.hpp"

namespace {

constexpr double kSample_s = 0.5;

anpc::plant::MujocoSettings paper_robot() {
  const std::string path = std::string(ANPC_SOURCE_DIR) + "/configs/robots/paper.xml";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::ostringstream text;
  text << in.rdbuf();
  anpc::plant::MujocoSettings s;
  s.model_xml = text.str();
  s.model_file = path;
  return s;
}

// A torque sequence that turns and accelerates within the robot's range.
anpc::Torques torques_at(long k) {
  return {0.004 + 0.003 * std::sin(0.7 * static_cast<double>(k)),
          0.005 + 0.003 * std::cos(0.9 * static_cast<double>(k))};
}

// MuJoCo alone: mj_step for as many steps as fill one sample, with the same controls.
void BM_MujocoMjStepPerSample(benchmark::State& state) {
  anpc::plant::Robot::Settings robot;
  robot.disturbance = anpc::plant::Disturbance::paper();
  // The plant's model and data, driven by mj_step directly.
  anpc::plant::MujocoPlant plant(paper_robot(), robot);
  mjModel* m = mj_copyModel(nullptr, plant.model());
  mjData* d = mj_copyData(nullptr, m, plant.data());
  const int steps = static_cast<int>(std::ceil(kSample_s / m->opt.timestep - 1e-9));
  long k = 0;
  for (auto _ : state) {
    const anpc::Torques tau = torques_at(k++);
    d->ctrl[0] = tau.y();
    d->ctrl[1] = tau.x();
    for (int i = 0; i < steps; ++i) mj_step(m, d);
    benchmark::DoNotOptimize(d->qpos[0]);
    if (k % 200 == 0) mj_resetData(m, d);
  }
  state.counters["steps_per_sample"] = steps;
  mj_deleteData(d);
  mj_deleteModel(m);
}
BENCHMARK(BM_MujocoMjStepPerSample)->Unit(benchmark::kMicrosecond);

// The plant's sample: the same steps with the disturbance, slip and the sub-step poses.
void BM_MujocoPlantStep(benchmark::State& state) {
  anpc::plant::Robot::Settings robot;
  robot.disturbance = anpc::plant::Disturbance::paper();
  anpc::plant::MujocoPlant plant(paper_robot(), robot);
  std::array<anpc::Pose, 10> poses{};
  long k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(plant.step(torques_at(k++), kSample_s, poses));
    if (k % 200 == 0) plant.reset({});
  }
}
BENCHMARK(BM_MujocoPlantStep)->Unit(benchmark::kMicrosecond);

// A whole closed-loop run of 20 s of the paper's lemniscate on paper.xml (41 samples: sensor,
// the anpc controller on the nominal model, plant), as time per sample.
void BM_MujocoClosedLoopSample(benchmark::State& state) {
  anpc::sim::Scenario scenario = anpc::sim::paper_lemniscate();
  anpc::sim::use_mujoco_robot(scenario, paper_robot());
  scenario.duration_s = 20.0;
  anpc::recipe::ControllerSpec spec = anpc::recipe::tuned_controller();
  spec.predictor = anpc::recipe::PredictorKind::Nominal;
  spec.feedforward = anpc::recipe::FeedforwardKind::ModelInverse;
  spec.apply_scenario(scenario);
  const auto reference = anpc::sim::make_trajectory(scenario.trajectory);
  const anpc::sim::ClosedLoopSettings settings =
      anpc::sim::closed_loop_settings(scenario, *reference);
  anpc::recipe::ControllerBundle bundle = anpc::recipe::build_controller(spec, {});
  const std::unique_ptr<anpc::plant::Plant> plant =
      anpc::plant::make_plant(settings.robot, settings.engine);
  long samples = 0;
  for (auto _ : state) {
    const anpc::sim::RunResult run =
        anpc::sim::run_closed_loop(settings, *reference, *bundle.controller, *plant);
    samples += run.metrics.samples - 1;  // the last sample applies no torque
    benchmark::DoNotOptimize(run.metrics.rms_after_transient);
  }
  state.counters["s_per_sample"] = benchmark::Counter(
      static_cast<double>(samples), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_MujocoClosedLoopSample)->Unit(benchmark::kMillisecond);

}  // namespace
