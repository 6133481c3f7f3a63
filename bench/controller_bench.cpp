// Benchmarks of the predictive controller with the settings of `anpc track` (N + 2 tail samples,
// Gauss-Newton, 20 iterations at most, the neural feedforward) and, in the step benchmarks, the
// identifier adapting online behind the recipe's dead zone (see Setup; the *_adapt_every_sample
// variants update its weights on every sample):
//   BM_HorizonGradient/N        one prediction over the horizon with its Jacobian, and the exact
//                               gradient (what one iteration of the optimisers pays at least);
//   BM_ControllerStep/<opt>/N   the whole step (observe and adapt, feedforward, optimisation), in
//                               the closed loop on the paper's lemniscate; only the step is timed;
//   BM_RealTimeIterationFeedback/<setup>/N  the real-time iteration's feedback phase alone;
//   BM_ClosedLoopLemniscate     the paper's 50 s run, plant and sensor included.
#include <benchmark/benchmark.h>

#include <chrono>
#include <memory>
#include <vector>

#include "anpc/control/feedforward.hpp"
#include "anpc/control/horizon_problem.hpp"
#include "anpc/control/nominal_predictor.hpp"
#include "anpc/plant/robot.hpp"
#include "anpc/plant/sensor.hpp"
#include "anpc/sim/closed_loop.hpp"
#include "bench_loop.hpp"

namespace {

using namespace anpc;
using namespace anpc::bench;
using control::Optimizer;

// Times body(problem, u) on the horizon problem of a state of the closed loop (the 20th sample
// of the lemniscate), with u the corrections the controller found there.
template <typename Body>
void at_closed_loop_state(benchmark::State& state, Body body) {
  Loop loop(static_cast<int>(state.range(0)), Setup{});
  for (int k = 0; k < 20; ++k) loop.sample();
  control::PredictiveController& c = loop.predictive();
  control::HorizonProblem& problem = c.problem();
  const Eigen::VectorXd u = c.corrections();
  for (auto _ : state) {
    body(problem, u);
    benchmark::ClobberMemory();
  }
}

// One prediction with the residual Jacobian, and the gradient J^T r.
void BM_HorizonGradient(benchmark::State& state) {
  Eigen::VectorXd gradient(2 * state.range(0));
  at_closed_loop_state(state, [&](control::HorizonProblem& problem, const Eigen::VectorXd& u) {
    benchmark::DoNotOptimize(problem.evaluate(u, control::HorizonProblem::Derivatives::Full));
    problem.gradient(gradient);
    benchmark::DoNotOptimize(gradient.data());
  });
}
BENCHMARK(BM_HorizonGradient)->Arg(1)->Arg(5)->Arg(10);

// The same gradient by the backward pass (adjoint) after a prediction without derivatives: what
// an iteration with a reused J^T J pays.
void BM_AdjointGradient(benchmark::State& state) {
  Eigen::VectorXd gradient(2 * state.range(0));
  at_closed_loop_state(state, [&](control::HorizonProblem& problem, const Eigen::VectorXd& u) {
    benchmark::DoNotOptimize(problem.evaluate(u, control::HorizonProblem::Derivatives::None));
    benchmark::DoNotOptimize(problem.adjoint_gradient(u, gradient));
    benchmark::DoNotOptimize(gradient.data());
  });
}
BENCHMARK(BM_AdjointGradient)->Arg(1)->Arg(5)->Arg(10);

// One prediction over the horizon without derivatives (a line-search trial).
void BM_HorizonPrediction(benchmark::State& state) {
  at_closed_loop_state(state, [](control::HorizonProblem& problem, const Eigen::VectorXd& u) {
    benchmark::DoNotOptimize(problem.evaluate(u, control::HorizonProblem::Derivatives::None));
  });
}
BENCHMARK(BM_HorizonPrediction)->Arg(1)->Arg(5)->Arg(10);

// The whole control step, replaying the inputs of the first closed-loop lap (recorded with the
// same controller but Gauss-Newton, so the step sees what it sees in the loop) without the plant,
// so that the CPU time is the step's alone. At each lap the identifier is put back as trained (a
// copy, about 1% of a lap), so every lap is the recorded one. Counter optimiser_iterations: per
// step.
void BM_ControllerStep(benchmark::State& state, const Setup& setup) {
  const int horizon = static_cast<int>(state.range(0));
  std::vector<LapSample> lap = recorded_lap(horizon, setup);
  Loop loop(horizon, setup);
  time_lap(state, lap, loop.controller(), [&] { loop.restore(); });
}
BENCHMARK_CAPTURE(BM_ControllerStep, gauss_newton, Setup{})->Arg(1)->Arg(5)->Arg(10);
// Gauss-Newton with the first iteration's J^T J and adjoint gradients.
BENCHMARK_CAPTURE(BM_ControllerStep, gauss_newton_reuse,
                  Setup{.optimizer = Optimizer::GaussNewtonReusedHessian})
    ->Arg(1)
    ->Arg(5)
    ->Arg(10);
BENCHMARK_CAPTURE(BM_ControllerStep, gradient, Setup{.optimizer = Optimizer::Gradient})
    ->Arg(1)
    ->Arg(5)
    ->Arg(10);
// The paper's optimiser at a rate at which its 20 fixed steps stay finite on this lap.
BENCHMARK_CAPTURE(BM_ControllerStep, paper,
                  Setup{.optimizer = Optimizer::Paper, .paper_learning_rate = 1e-4})
    ->Arg(1)
    ->Arg(5)
    ->Arg(10);
// One iteration per step, continued by the warm start at the next (real-time iteration), on
// the lap it records itself: what one iteration costs, at the price in closed loop that
// docs/performance.md measures.
BENCHMARK_CAPTURE(BM_ControllerStep, gauss_newton_one_iteration, Setup{.max_iterations = 1})
    ->Arg(5)
    ->Arg(10);
// The real-time iteration (prepare() and feedback() in the one call), on the converged lap; the
// first sample of each lap (1 in 101) is solved to convergence, as after every reset.
BENCHMARK_CAPTURE(BM_ControllerStep, rti, Setup{.optimizer = Optimizer::RealTimeIteration})
    ->Arg(5)
    ->Arg(10);

// The step on the samples that continue a plan, the lap's first (solved to convergence from
// zero after the reset, 1 sample in 101 in BM_ControllerStep) outside the timing.
void BM_ControllerStepContinuing(benchmark::State& state, const Setup& setup) {
  const int horizon = static_cast<int>(state.range(0));
  std::vector<LapSample> lap = recorded_lap(horizon, setup);
  Loop loop(horizon, setup);
  time_lap_continuing(state, lap, loop.controller(), [&] { loop.restore(); });
}
BENCHMARK_CAPTURE(BM_ControllerStepContinuing, gauss_newton, Setup{})
    ->Arg(5)
    ->Arg(10)
    ->UseManualTime();
BENCHMARK_CAPTURE(BM_ControllerStepContinuing, rti,
                  Setup{.optimizer = Optimizer::RealTimeIteration})
    ->Arg(5)
    ->Arg(10)
    ->UseManualTime();

// The real-time iteration's feedback phase alone, what a robot waits for between the measurement
// and the torques: prepare() runs outside the timing (wall time by the steady clock, as the
// benchmark's manual time).
void BM_RealTimeIterationFeedback(benchmark::State& state, const Setup& setup) {
  const int horizon = static_cast<int>(state.range(0));
  std::vector<LapSample> lap = recorded_lap(horizon, setup);
  Loop loop(horizon, setup);
  control::RealTimeIteration& c = loop.real_time_iteration();
  control::ControlOutput output;
  std::size_t k = 0;
  for (auto _ : state) {
    if (k == lap.size()) k = 0;
    if (k == 0) loop.restore();
    LapSample& s = lap[k++];
    s.input.reference = s.window;
    (void)c.prepare(s.input);
    const auto start = std::chrono::steady_clock::now();
    c.feedback(s.input, output);
    const auto stop = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(output.tau.data());
    state.SetIterationTime(std::chrono::duration<double>(stop - start).count());
  }
}
BENCHMARK_CAPTURE(BM_RealTimeIterationFeedback, adapt,
                  Setup{.optimizer = Optimizer::RealTimeIteration})
    ->Arg(5)
    ->Arg(10)
    ->UseManualTime();
// Without the identifier's online adaptation (its gate and RLS), which the feedback phase runs
// with the estimate.
BENCHMARK_CAPTURE(BM_RealTimeIterationFeedback, no_adapt,
                  Setup{.optimizer = Optimizer::RealTimeIteration, .adapt = false})
    ->Arg(5)
    ->UseManualTime();
BENCHMARK_CAPTURE(BM_ControllerStep, rti_no_adapt,
                  Setup{.optimizer = Optimizer::RealTimeIteration, .adapt = false})
    ->Arg(5);

// The recursive least squares on every sample (no dead zone), what a step pays while the
// identifier adapts: the worst case of the default.
BENCHMARK_CAPTURE(BM_ControllerStep, gauss_newton_adapt_every_sample,
                  Setup{.adapt_every_sample = true})
    ->Arg(5);
BENCHMARK_CAPTURE(BM_ControllerStep, rti_adapt_every_sample,
                  Setup{.optimizer = Optimizer::RealTimeIteration, .adapt_every_sample = true})
    ->Arg(5);
BENCHMARK_CAPTURE(BM_RealTimeIterationFeedback, adapt_every_sample,
                  Setup{.optimizer = Optimizer::RealTimeIteration, .adapt_every_sample = true})
    ->Arg(5)
    ->UseManualTime();

// Without the two tail samples (tail_steps 0): at most what a terminal cost in their place would
// save in the step's work (it adds rows of its own and changes the closed loop;
// docs/performance.md).
BENCHMARK_CAPTURE(BM_ControllerStep, gauss_newton_no_tail, Setup{.tail_steps = 0})->Arg(5);
BENCHMARK_CAPTURE(BM_ControllerStep, rti_no_tail,
                  Setup{.optimizer = Optimizer::RealTimeIteration, .tail_steps = 0})
    ->Arg(5);

// What the parts cost: without the identifier's adaptation, with the
// model-inverse feedforward instead of the MLP, and with the physics as the predictor.
BENCHMARK_CAPTURE(BM_ControllerStep, gauss_newton_no_adapt, Setup{.adapt = false})->Arg(5);
BENCHMARK_CAPTURE(BM_ControllerStep, gauss_newton_no_plan_limits, Setup{.plan_limits = false})
    ->Arg(5);
BENCHMARK_CAPTURE(BM_ControllerStep, gauss_newton_no_speed_terms, Setup{.speed_terms = false})
    ->Arg(5)
    ->Arg(10);
BENCHMARK_CAPTURE(BM_ControllerStep, gauss_newton_model_inverse, Setup{.neural_feedforward = false})
    ->Arg(5);
BENCHMARK_CAPTURE(BM_ControllerStep, gauss_newton_nominal,
                  Setup{.predictor = PredictorKind::Nominal})
    ->Arg(5)
    ->Arg(10);
// The step with its state estimator, the EKF on the predictor's state behind a noisy pose:
// compare with gauss_newton_no_adapt/5 and gauss_newton_nominal/5 (docs/robustness.md).
BENCHMARK_CAPTURE(BM_ControllerStep, gauss_newton_ekf, Setup{.adapt = false, .ekf = true})->Arg(5);
// The default step behind the EKF (adapting behind its gate, whose floor is the sensor's noise):
// what BM_PeerStep/<solver>_neural_estimator/5 compares with.
BENCHMARK_CAPTURE(BM_ControllerStep, gauss_newton_estimator, Setup{.ekf = true})->Arg(5);
BENCHMARK_CAPTURE(BM_ControllerStep, gauss_newton_nominal_ekf,
                  Setup{.predictor = PredictorKind::Nominal, .ekf = true})
    ->Arg(5);

// The paper's 50 s lemniscate (101 samples) with `anpc track`'s default controller (neural
// feedforward, no online adaptation), plant, disturbance and sensor included; a fresh
// identifier and feedforward each run, made outside the timing.
void BM_ClosedLoopLemniscate(benchmark::State& state, PredictorKind predictor) {
  const sim::Scenario scenario = sim::paper_lemniscate();
  const auto reference = sim::make_trajectory(scenario.trajectory);
  const sim::ClosedLoopSettings settings = sim::closed_loop_settings(scenario, *reference);
  const Setup setup{.predictor = predictor, .adapt = false};
  for (auto _ : state) {
    state.PauseTiming();
    auto model = make_predictor(setup, scenario.sample_time_s);
    auto feedforward = make_feedforward(setup, scenario.sample_time_s);
    control::PredictiveController controller(bench::track_context(),
                                             bench::track_settings(5, Optimizer::GaussNewton),
                                             *model, *feedforward);
    state.ResumeTiming();
    const sim::RunResult run = sim::run_closed_loop(settings, *reference, controller);
    benchmark::DoNotOptimize(run.metrics.mse.data());
  }
}
BENCHMARK_CAPTURE(BM_ClosedLoopLemniscate, neural, PredictorKind::Neural)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ClosedLoopLemniscate, nominal, PredictorKind::Nominal)
    ->Unit(benchmark::kMillisecond);

}  // namespace
