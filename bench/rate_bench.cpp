// The control step at any control rate (docs/control.md, "Any control rate"):
//   BM_ControllerStepAtRate/<Ts in ms>  `anpc track`'s default controller (recipe::
//       tuned_controller: a horizon of 2.5 s on the prediction step the recipe picks, the
//       networks learnt at that step, the identifier adapting behind its dead zone), on the
//       inputs of the paper lemniscate's 50 s lap at that sample time, replayed; only the step
//       is timed. Counters: prediction_steps (N), stride (control samples per prediction step).
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <vector>

#include "anpc/control/predictive_controller.hpp"
#include "anpc/ident/identifier.hpp"
#include "anpc/plant/robot.hpp"
#include "anpc/recipe/controller_spec.hpp"
#include "anpc/recipe/run.hpp"
#include "anpc/sim/scenario.hpp"
#include "anpc/trajectory/trajectory.hpp"
#include "bench_loop.hpp"

namespace {

using namespace anpc;

struct AtRate {
  sim::Scenario scenario;
  recipe::ControllerSpec spec;  // resolved for the scenario
  recipe::TrainedModels models;
};

// The lemniscate at `ts_s` with the recipe's controller and its networks, trained once per rate.
const AtRate& at_rate(double ts_s) {
  static std::map<double, AtRate> cache;
  auto it = cache.find(ts_s);
  if (it != cache.end()) return it->second;
  AtRate r;
  r.scenario = sim::paper_lemniscate();
  r.scenario.sample_time_s = ts_s;
  r.spec = recipe::tuned_controller();
  r.spec.apply_scenario(r.scenario);
  r.models = recipe::train_models(r.scenario, r.spec);
  return cache.emplace(ts_s, std::move(r)).first->second;
}

// The inputs the step saw over the lap, in closed loop with the same controller.
std::vector<bench::LapSample> record_lap(const AtRate& r) {
  recipe::ControllerBundle bundle = recipe::build_controller(r.spec, r.models);
  control::Controller& controller = *bundle.controller;
  const double ts = r.scenario.sample_time_s;
  const auto samples = static_cast<int>(std::lround(50.0 / ts)) + 1;
  plant::Robot robot(r.scenario.robot);
  const trajectory::Lemniscate reference;
  const Pose start = trajectory::Lemniscate::paper_initial_pose();
  robot.reset({start.x(), start.y(), start.z(), 0.0, 0.0});
  controller.reset(start);
  std::vector<Pose> window(static_cast<std::size_t>(controller.horizon()) + 1);
  std::vector<bench::LapSample> lap(static_cast<std::size_t>(samples));
  control::ControlInput input;
  input.reference = window;
  control::ControlOutput output;
  for (int k = 0; k < samples; ++k) {
    reference.sample_window(k, ts, window);
    input.t_s = k * ts;
    input.measured_pose = robot.state().pose();
    bench::LapSample& s = lap[static_cast<std::size_t>(k)];
    s.input = input;
    s.window = window;
    controller.step(input, output);
    input.last_applied = robot.step(output.tau, ts);
  }
  return lap;
}

void BM_ControllerStepAtRate(benchmark::State& state) {
  const double ts_s = 1e-3 * static_cast<double>(state.range(0));
  const AtRate& r = at_rate(ts_s);
  std::vector<bench::LapSample> lap = record_lap(r);
  recipe::ControllerBundle bundle = recipe::build_controller(r.spec, r.models);
  recipe::ControllerBundle pristine = recipe::build_controller(r.spec, r.models);
  bench::time_lap(state, lap, *bundle.controller, [&] {
    bench::restore_identifier(*bundle.predictor, *pristine.predictor);
    bundle.controller->reset(trajectory::Lemniscate::paper_initial_pose());
  });
  const auto& anpc = dynamic_cast<const control::PredictiveController&>(*bundle.controller);
  state.counters["prediction_steps"] = anpc.settings().horizon;
  state.counters["stride"] = anpc.stride();
}
BENCHMARK(BM_ControllerStepAtRate)->Arg(500)->Arg(200)->Arg(100)->Arg(50)->Arg(20)->Arg(10);

}  // namespace
