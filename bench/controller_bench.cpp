// Benchmarks of the predictive controller with the settings of `anpc track` (N + 2 tail samples,
// Gauss-Newton, 20 iterations at most, the neural feedforward) and, in the step benchmarks, the
// identifier adapting online (see Setup):
//   BM_HorizonGradient/N        one prediction over the horizon with its Jacobian, and the exact
//                               gradient (what one iteration of the optimisers pays at least);
//   BM_ControllerStep/<opt>/N   the whole step (observe and adapt, feedforward, optimisation), in
//                               the closed loop on the paper's lemniscate; only the step is timed;
//   BM_ClosedLoopLemniscate     the paper's 50 s run, plant and sensor included.
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "../tests/control/predictive_controller_access.hpp"
#include "anpc/control/feedforward.hpp"
#include "anpc/control/nominal_predictor.hpp"
#include "anpc/plant/robot.hpp"
#include "anpc/plant/sensor.hpp"
#include "anpc/sim/closed_loop.hpp"
#include "bench_models.hpp"

namespace {

using namespace anpc;
using control::Optimizer;
using Access = control::PredictiveControllerTestAccess;

enum class PredictorKind { Neural, Nominal };

// What a benchmark's controller is made of. The default is the whole control step
// (docs/performance.md, "The benchmarks"): the neural feedforward (the paper's MLP, `anpc track`'s
// default) and the identifier adapting online.
struct Setup {
  Optimizer optimizer = Optimizer::GaussNewton;
  PredictorKind predictor = PredictorKind::Neural;
  bool adapt = true;               ///< the identifier's online RLS
  bool neural_feedforward = true;  ///< else the model inverse (cost about nil)
  double paper_learning_rate = 1.0;
  int max_iterations = 20;  ///< 1: one Gauss-Newton iteration per step (real-time iteration)
  /// The EKF behind a sensor with pose noise 0.01 m / 0.02 rad (docs/robustness.md); else the
  /// ideal sensor and no estimator.
  bool ekf = false;
  /// The speed weight and the speed limits of the recipe (docs/control.md, "A start a robot can
  /// take"); false: neither (three residual rows per predicted sample instead of six).
  bool speed_terms = true;
  /// The plan keeps to the speed limits too (the default motion_limit_weight, two rows per
  /// sample); false: only the applied torque (weight 0).
  bool plan_limits = true;
};

plant::SensorSettings sensor_for(const Setup& setup) {
  plant::SensorSettings s;
  if (setup.ekf) {
    s.noise_std_position_m = 0.01;
    s.noise_std_heading_rad = 0.02;
  }
  return s;
}

std::unique_ptr<control::Predictor> make_predictor(const Setup& setup, double ts_s) {
  if (setup.predictor == PredictorKind::Nominal) {
    return std::make_unique<control::NominalPredictor>(
        control::NominalPredictor::Settings{plant::Parameters{}, ts_s, 2});
  }
  ident::AdaptationSettings adaptation;
  adaptation.enabled = setup.adapt;
  return std::make_unique<ident::PostureIdentifier>(bench::trained_identifier(), adaptation);
}

std::unique_ptr<control::Feedforward> make_feedforward(const Setup& setup, double ts_s) {
  if (setup.neural_feedforward) {
    return std::make_unique<control::NeuralFeedforward>(bench::trained_feedforward(), nullptr);
  }
  return std::make_unique<control::ModelInverseFeedforward>(plant::Parameters{}, ts_s);
}

// The closed loop of the paper's lemniscate, one sample at a time; laps of 50 s repeat.
class Loop {
 public:
  Loop(int horizon, const Setup& setup)
      : scenario_(sim::paper_lemniscate()),
        predictor_(make_predictor(setup, scenario_.sample_time_s)),
        pristine_(make_predictor(setup, scenario_.sample_time_s)),
        feedforward_(make_feedforward(setup, scenario_.sample_time_s)),
        controller_(settings(horizon, setup), *predictor_, *feedforward_),
        robot_(scenario_.robot),
        sensor_(sensor_for(setup)),
        window_(static_cast<std::size_t>(controller_.horizon()) + 1) {
    input_.reference = window_;
    restart();
  }

  static control::PredictiveSettings settings(int horizon, const Setup& setup) {
    control::PredictiveSettings s = bench::track_settings(horizon, setup.optimizer);
    s.paper_learning_rate = setup.paper_learning_rate;
    s.max_iterations = setup.max_iterations;
    if (!setup.plan_limits) s.motion_limit_weight = 0.0;
    if (!setup.speed_terms) {
      s.q_v = 0.0;
      s.motion = control::MotionLimits::none();
    }
    s.estimator =
        estimation::EstimatorSettings::from_sensor(sensor_for(setup), s.sample_time_s, {});
    return s;
  }

  /// One sample of the loop.
  void sample() {
    if (k_ > kSamplesPerLap) restart();
    const double ts = scenario_.sample_time_s;
    const double t = k_ * ts;
    reference_.sample_window(k_, ts, window_);
    input_.t_s = t;
    input_.measured_pose = sensor_.measure(robot_.state().pose());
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
    sensor_.reset(start);
    input_.last_applied.setZero();
    k_ = 0;
  }

  sim::Scenario scenario_;
  std::unique_ptr<control::Predictor> predictor_, pristine_;
  std::unique_ptr<control::Feedforward> feedforward_;
  control::PredictiveController controller_;
  plant::Robot robot_;
  plant::PoseSensor sensor_;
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
  Loop loop(static_cast<int>(state.range(0)), Setup{});
  for (int k = 0; k < 20; ++k) loop.sample();
  control::PredictiveController& c = loop.controller();
  Access::prepare(c, loop.input());
  const Eigen::VectorXd u = Access::corrections(c);
  for (auto _ : state) {
    body(c, u);
    benchmark::ClobberMemory();
  }
}

// One prediction with the residual Jacobian, and the gradient J^T r.
void BM_HorizonGradient(benchmark::State& state) {
  Eigen::VectorXd gradient(2 * state.range(0));
  at_closed_loop_state(state, [&](control::PredictiveController& c, const Eigen::VectorXd& u) {
    benchmark::DoNotOptimize(Access::predict_horizon(c, u, true));
    Access::horizon_gradient(c, gradient);
    benchmark::DoNotOptimize(gradient.data());
  });
}
BENCHMARK(BM_HorizonGradient)->Arg(1)->Arg(5)->Arg(10);

// The same gradient by the backward pass (adjoint) after a prediction without derivatives: what
// an iteration with a reused J^T J pays.
void BM_AdjointGradient(benchmark::State& state) {
  Eigen::VectorXd gradient(2 * state.range(0));
  at_closed_loop_state(state, [&](control::PredictiveController& c, const Eigen::VectorXd& u) {
    benchmark::DoNotOptimize(Access::predict_horizon(c, u, false));
    benchmark::DoNotOptimize(Access::adjoint_gradient(c, u, gradient));
    benchmark::DoNotOptimize(gradient.data());
  });
}
BENCHMARK(BM_AdjointGradient)->Arg(1)->Arg(5)->Arg(10);

// One prediction over the horizon without derivatives (a line-search trial).
void BM_HorizonPrediction(benchmark::State& state) {
  at_closed_loop_state(state, [](control::PredictiveController& c, const Eigen::VectorXd& u) {
    benchmark::DoNotOptimize(Access::predict_horizon(c, u, false));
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
  struct Sample {
    control::ControlInput input;
    std::vector<Pose> window;
  };
  std::vector<Sample> lap(101);
  {
    // Recorded with Gauss-Newton (in closed loop with these weights gradient descent tracks to
    // tens of centimetres and the paper's optimiser loses the robot, docs/control.md), so that
    // every optimiser is timed on the same, sane inputs.
    Setup recording = setup;
    recording.optimizer = Optimizer::GaussNewton;
    Loop loop(horizon, recording);
    for (Sample& s : lap) {
      const Torques applied = loop.input().last_applied;
      loop.sample();
      // What the step saw: sample() fills the input, steps, then sets the torques applied.
      s.input = loop.input();
      s.input.last_applied = applied;
      s.window.assign(loop.input().reference.begin(), loop.input().reference.end());
    }
  }
  Loop loop(horizon, setup);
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
// What the parts cost: without the identifier's adaptation (`anpc track`'s default), with the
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
    ->Arg(5);
// The step with its state estimator, the EKF on the predictor's state behind a noisy pose:
// compare with gauss_newton_no_adapt/5 and gauss_newton_nominal/5 (docs/robustness.md).
BENCHMARK_CAPTURE(BM_ControllerStep, gauss_newton_ekf, Setup{.adapt = false, .ekf = true})->Arg(5);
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
    control::PredictiveController controller(bench::track_settings(5, Optimizer::GaussNewton),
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
