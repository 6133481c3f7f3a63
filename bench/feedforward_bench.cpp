// Benchmarks of the feedforward neural controller: its default offline training through the
// identifier, and one real-time sample (tau_ref over the horizon of the default controller,
// then the online adaptation step).
#include <benchmark/benchmark.h>

#include <vector>

#include "anpc/control/neural_feedforward.hpp"
#include "anpc/ident/data.hpp"
#include "anpc/ident/identifier.hpp"
#include "anpc/ident/training.hpp"
#include "anpc/learning/feedforward_training.hpp"
#include "anpc/trajectory/trajectory.hpp"
#include "bench_models.hpp"

namespace {

using namespace anpc;

using bench::trained_feedforward;
using bench::trained_identifier;

// The default training: 40 references x 60 samples, 400 epochs of back-propagation through the
// identifier and time.
void BM_FeedforwardTraining(benchmark::State& state) {
  const ident::PostureIdentifier identifier(trained_identifier());
  for (auto _ : state) {
    auto result = learning::train_feedforward(identifier);
    benchmark::DoNotOptimize(result.final_loss);
  }
}
BENCHMARK(BM_FeedforwardTraining)->Unit(benchmark::kMillisecond)->Iterations(1);

// One sample: tau_ref for `range(0)` samples of one window (the controller asks for N + tail,
// 7 at N = 5) and the adaptation step (on when range(1) is 1).
void BM_FeedforwardStep(benchmark::State& state) {
  ident::PostureIdentifier identifier(trained_identifier());
  control::NeuralFeedforwardSettings settings;
  settings.adapt = state.range(1) != 0;
  control::NeuralFeedforward ff(trained_feedforward(), &identifier, settings);
  const trajectory::Lemniscate lemniscate;
  std::vector<Pose> window(static_cast<std::size_t>(state.range(0)) + 2);
  lemniscate.sample(10.0, 0.5, window);
  identifier.reset(window[0]);
  ff.reset(window[0]);
  control::ControlInput input;
  input.t_s = 10.0;
  input.measured_pose = window[0];
  input.reference = window;
  std::vector<Torques> out(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    ff.reference_torques(input, out);
    ff.adapt(input, out[0]);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_FeedforwardStep)->Args({8, 0})->Args({8, 1})->Args({1, 0});

// The same along a lap of the lemniscate, one window per sample as the closed loop makes them:
// each window is the last one shifted, so that only samples k and k + range(0) - 1 make a
// forward pass (without adaptation; with it the weights change every sample and nothing is
// reused, as in BM_FeedforwardStep/8/1).
void BM_FeedforwardLap(benchmark::State& state) {
  control::NeuralFeedforward ff(trained_feedforward(), nullptr);
  const trajectory::Lemniscate lemniscate;
  const auto samples = static_cast<std::size_t>(state.range(0));
  std::vector<std::vector<Pose>> windows(101, std::vector<Pose>(samples + 2));
  for (std::size_t k = 0; k < windows.size(); ++k) {
    lemniscate.sample_window(static_cast<long>(k), 0.5, windows[k]);
  }
  ff.reset(windows[0][0]);
  control::ControlInput input;
  std::vector<Torques> out(samples);
  std::size_t k = 0;
  for (auto _ : state) {
    if (k == windows.size()) k = 0;
    input.t_s = 0.5 * static_cast<double>(k);
    input.reference = windows[k];
    input.measured_pose = windows[k][0];
    ff.reference_torques(input, out);
    ff.adapt(input, out[0]);
    ++k;
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.counters["reused"] = benchmark::Counter(static_cast<double>(ff.reused_windows()),
                                                benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_FeedforwardLap)->Arg(7)->Arg(12);  // N + tail at N = 5 and 10

}  // namespace
