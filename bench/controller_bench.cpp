// Benchmarks of the predictive controller with the settings of `anpc track` (N + 2 tail samples,
// Gauss-Newton, 20 iterations at most, the adapting neural identifier, the model-inverse
// feedforward):
//   BM_HorizonGradient/N        one prediction over the horizon with its Jacobian, and the exact
//                               gradient (what one iteration of the optimisers pays at least);
//   BM_ControllerStep/<opt>/N   the whole step (observe and adapt, feedforward, optimisation), in
//                               the closed loop on the paper's lemniscate; only the step is timed;
//   BM_ClosedLoopLemniscate     the paper's 50 s run, plant and sensor included.
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "anpc/control/feedforward.hpp"
#include "anpc/control/nominal_predictor.hpp"
#include "anpc/plant/robot.hpp"
#include "anpc/sim/closed_loop.hpp"
#include "bench_models.hpp"

namespace {

using namespace anpc;
using control::Optimizer;

enum class PredictorKind { Neural, Nominal };

std::unique_ptr<control::Predictor> make_predictor(PredictorKind kind, double ts_s) {
  if (kind == PredictorKind::Nominal) {
    return std::make_unique<control::NominalPredictor>(
        control::NominalPredictor::Settings{plant::Parameters{}, ts_s, 2});
  }
  ident::AdaptationSettings adaptation;
  adaptation.enabled = true;
  return std::make_unique<ident::PostureIdentifier>(bench::trained_identifier(), adaptation);
}

// The closed loop of the paper's lemniscate, one sample at a time; laps of 50 s repeat.
class Loop {
 public:
  Loop(int horizon, Optimizer optimizer, PredictorKind predictor, bool reuse_hessian = false)
      : scenario_(sim::paper_lemniscate()),
        predictor_(make_predictor(predictor, scenario_.sample_time_s)),
        pristine_(make_predictor(predictor, scenario_.sample_time_s)),
        feedforward_(plant::Parameters{}, scenario_.sample_time_s),
        controller_(bench::track_settings(horizon, optimizer, reuse_hessian), *predictor_,
                    feedforward_),
        robot_(scenario_.robot),
        window_(static_cast<std::size_t>(controller_.horizon()) + 1) {
    input_.reference = window_;
    restart();
  }

  /// One sample of the loop.
  void sample() {
    if (k_ > kSamplesPerLap) restart();
    const double ts = scenario_.sample_time_s;
    const double t = k_ * ts;
    reference_.sample(t, ts, window_);
    input_.t_s = t;
    input_.measured_pose = robot_.state().pose();
    controller_.step(input_, output_);
    input_.last_applied = robot_.step(output_.tau, ts);
    ++k_;
  }

  /// Restarts the lap and puts the predictor back as it was before any adaptation.
  void restore() {
    if (auto* identifier = dynamic_cast<ident::PostureIdentifier*>(predictor_.get())) {
      *identifier = *dynamic_cast<const ident::PostureIdentifier*>(pristine_.get());
    }
    restart();
  }
  control::PredictiveController& controller() { return controller_; }
  const control::ControlInput& input() const { return input_; }
  const control::ControlOutput& output() const { return output_; }

 private:
  static constexpr int kSamplesPerLap = 100;  // 50 s at Ts = 0.5 s

  void restart() {
    const Pose start = trajectory::Lemniscate::paper_initial_pose();
    robot_.reset({start.x(), start.y(), start.z(), 0.0, 0.0});
    controller_.reset(start);
    input_.last_applied.setZero();
    k_ = 0;
  }

  sim::Scenario scenario_;
  std::unique_ptr<control::Predictor> predictor_, pristine_;
  control::ModelInverseFeedforward feedforward_;
  control::PredictiveController controller_;
  plant::Robot robot_;
  trajectory::Lemniscate reference_;
  std::vector<Pose> window_;
  control::ControlInput input_;
  control::ControlOutput output_;
  int k_ = 0;
};

// Times body(controller, u) at a state of the closed loop (after 20 samples of the lemniscate),
// with u the corrections the controller starts from there.
template <typename Body>
void at_closed_loop_state(benchmark::State& state, Body body) {
  Loop loop(static_cast<int>(state.range(0)), Optimizer::GaussNewton, PredictorKind::Neural);
  for (int k = 0; k < 20; ++k) loop.sample();
  control::PredictiveController& c = loop.controller();
  c.prepare(loop.input());
  const Eigen::VectorXd u = c.corrections();
  for (auto _ : state) {
    body(c, u);
    benchmark::ClobberMemory();
  }
}

// One prediction with the residual Jacobian, and the gradient J^T r.
void BM_HorizonGradient(benchmark::State& state) {
  Eigen::VectorXd gradient(2 * state.range(0));
  at_closed_loop_state(state, [&](control::PredictiveController& c, const Eigen::VectorXd& u) {
    benchmark::DoNotOptimize(c.predict_horizon(u, true));
    c.horizon_gradient(gradient);
    benchmark::DoNotOptimize(gradient.data());
  });
}
BENCHMARK(BM_HorizonGradient)->Arg(1)->Arg(5)->Arg(10);

// The same gradient by the backward pass (adjoint) after a prediction without derivatives: what
// an iteration with a reused J^T J pays.
void BM_AdjointGradient(benchmark::State& state) {
  Eigen::VectorXd gradient(2 * state.range(0));
  at_closed_loop_state(state, [&](control::PredictiveController& c, const Eigen::VectorXd& u) {
    benchmark::DoNotOptimize(c.predict_horizon(u, false));
    benchmark::DoNotOptimize(c.adjoint_gradient(u, gradient));
    benchmark::DoNotOptimize(gradient.data());
  });
}
BENCHMARK(BM_AdjointGradient)->Arg(1)->Arg(5)->Arg(10);

// One prediction over the horizon without derivatives (a line-search trial).
void BM_HorizonPrediction(benchmark::State& state) {
  at_closed_loop_state(state, [](control::PredictiveController& c, const Eigen::VectorXd& u) {
    benchmark::DoNotOptimize(c.predict_horizon(u, false));
  });
}
BENCHMARK(BM_HorizonPrediction)->Arg(1)->Arg(5)->Arg(10);

// The whole control step, replaying the inputs of the first closed-loop lap (recorded with the
// same controller, so the step sees what it sees in the loop) without the plant, so that the CPU
// time is the step's alone. At each lap the identifier is put back as trained (a copy, about 1%
// of a lap), so every lap is the recorded one. Counter optimiser_iterations: per step.
void BM_ControllerStep(benchmark::State& state, Optimizer optimizer, PredictorKind predictor,
                       bool reuse_hessian = false) {
  const int horizon = static_cast<int>(state.range(0));
  struct Sample {
    control::ControlInput input;
    std::vector<Pose> window;
  };
  std::vector<Sample> lap(101);
  {
    Loop loop(horizon, optimizer, predictor, reuse_hessian);
    for (Sample& s : lap) {
      const Torques applied = loop.input().last_applied;
      loop.sample();
      // What the step saw: sample() fills the input, steps, then sets the torques applied.
      s.input = loop.input();
      s.input.last_applied = applied;
      s.window.assign(loop.input().reference.begin(), loop.input().reference.end());
    }
  }
  Loop loop(horizon, optimizer, predictor, reuse_hessian);
  control::PredictiveController& c = loop.controller();
  control::ControlOutput output;
  double iterations = 0.0;
  std::size_t k = 0;
  for (auto _ : state) {
    if (k == lap.size()) k = 0;
    if (k == 0) loop.restore();
    Sample& s = lap[k++];
    s.input.reference = s.window;
    c.step(s.input, output);
    iterations += output.iterations;
    benchmark::DoNotOptimize(output.tau.data());
  }
  state.counters["optimiser_iterations"] =
      benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}
BENCHMARK_CAPTURE(BM_ControllerStep, gauss_newton, Optimizer::GaussNewton, PredictorKind::Neural)
    ->Arg(1)
    ->Arg(5)
    ->Arg(10);
// Gauss-Newton with the first iteration's J^T J and adjoint gradients (reuse_hessian = true).
BENCHMARK_CAPTURE(BM_ControllerStep, gauss_newton_reuse, Optimizer::GaussNewton,
                  PredictorKind::Neural, true)
    ->Arg(1)
    ->Arg(5)
    ->Arg(10);
BENCHMARK_CAPTURE(BM_ControllerStep, gradient, Optimizer::Gradient, PredictorKind::Neural)
    ->Arg(1)
    ->Arg(5)
    ->Arg(10);
BENCHMARK_CAPTURE(BM_ControllerStep, paper, Optimizer::Paper, PredictorKind::Neural)
    ->Arg(1)
    ->Arg(5)
    ->Arg(10);
BENCHMARK_CAPTURE(BM_ControllerStep, gauss_newton_nominal, Optimizer::GaussNewton,
                  PredictorKind::Nominal)
    ->Arg(5);

// The paper's 50 s lemniscate (101 samples) with the default controller, plant, disturbance and
// sensor included; a fresh (unadapted) identifier each run, made outside the timing.
void BM_ClosedLoopLemniscate(benchmark::State& state, PredictorKind predictor) {
  const sim::Scenario scenario = sim::paper_lemniscate();
  const auto reference = sim::make_trajectory(scenario.trajectory);
  const sim::ClosedLoopSettings settings = sim::closed_loop_settings(scenario, *reference);
  control::ModelInverseFeedforward feedforward(plant::Parameters{}, scenario.sample_time_s);
  for (auto _ : state) {
    state.PauseTiming();
    auto model = make_predictor(predictor, scenario.sample_time_s);
    control::PredictiveController controller(bench::track_settings(5, Optimizer::GaussNewton),
                                             *model, feedforward);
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
