#pragma once
// The closed loop the step benchmarks run (bench/controller_bench.cpp, bench/peers/): what a
// benchmark's controller is made of, the paper's lemniscate one sample at a time, and a lap of
// its inputs recorded once and replayed to the controller being timed.

#include <benchmark/benchmark.h>

#include <cassert>
#include <chrono>
#include <memory>
#include <vector>

#include "anpc/control/feedforward.hpp"
#include "anpc/control/nominal_predictor.hpp"
#include "anpc/control/predictive_controller.hpp"
#include "anpc/control/real_time_iteration.hpp"
#include "anpc/plant/robot.hpp"
#include "anpc/plant/sensor.hpp"
#include "anpc/sim/closed_loop.hpp"
#include "bench_models.hpp"

namespace anpc::bench {

using control::Optimizer;

enum class PredictorKind { Neural, Nominal };

// What a benchmark's controller is made of. The default is the whole control step
// (docs/performance.md, "The benchmarks"): the neural feedforward (the paper's MLP, `anpc track`'s
// default) and the identifier adapting online.
struct Setup {
  Optimizer optimizer = Optimizer::GaussNewton;
  PredictorKind predictor = PredictorKind::Neural;
  bool adapt = true;  ///< the identifier's online RLS, behind the recipe's dead zone
  /// The RLS on every sample (no dead zone): what a step costs while the identifier adapts.
  bool adapt_every_sample = false;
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
  /// Samples judged past the horizon; negative: the recipe's (2). 0 measures the step without
  /// the tail's directions (docs/performance.md, "Why the step targets are not met").
  int tail_steps = -1;
};

inline plant::SensorSettings sensor_for(const Setup& setup) {
  plant::SensorSettings s;
  if (setup.ekf) {
    s.noise_std_position_m = 0.01;
    s.noise_std_heading_rad = 0.02;
  }
  return s;
}

/// The physics as the predictor: the catalogue robot, 2 quadrature panels per sample.
inline control::NominalPredictor::Settings nominal_settings(double ts_s) {
  return {plant::Parameters{}, ts_s, 2};
}

inline std::unique_ptr<control::Predictor> make_predictor(const Setup& setup, double ts_s) {
  if (setup.predictor == PredictorKind::Nominal) {
    return std::make_unique<control::NominalPredictor>(nominal_settings(ts_s));
  }
  // The recipe's adaptation (recipe::tuned_controller), as `anpc track` runs it.
  ident::AdaptationSettings adaptation = recipe::tuned_controller().adaptation;
  adaptation.enabled = setup.adapt;
  if (setup.adapt_every_sample) adaptation.dead_zone_m = 0.0;
  // The gate's noise floor, as recipe::ControllerSpec::apply_scenario sets it from the sensor.
  adaptation.position_noise_std_m = sensor_for(setup).noise_std_position_m;
  return std::make_unique<ident::PostureIdentifier>(bench::trained_identifier(), adaptation);
}

inline std::unique_ptr<control::Feedforward> make_feedforward(const Setup& setup, double ts_s) {
  if (setup.neural_feedforward) {
    return std::make_unique<control::NeuralFeedforward>(bench::trained_feedforward(), nullptr);
  }
  return std::make_unique<control::ModelInverseFeedforward>(plant::Parameters{}, ts_s);
}

/// Puts an identifier predictor back as `pristine` holds it (its weights before any online
/// adaptation); any other predictor does not adapt and is left as it is.
inline void restore_identifier(control::Predictor& live, const control::Predictor& pristine) {
  if (auto* identifier = dynamic_cast<ident::PostureIdentifier*>(&live)) {
    *identifier = dynamic_cast<const ident::PostureIdentifier&>(pristine);
  }
}

// The closed loop of the paper's lemniscate, one sample at a time; laps of 50 s repeat.
class Loop {
 public:
  Loop(int horizon, const Setup& setup)
      : scenario_(sim::paper_lemniscate()),
        predictor_(make_predictor(setup, scenario_.sample_time_s)),
        pristine_(make_predictor(setup, scenario_.sample_time_s)),
        feedforward_(make_feedforward(setup, scenario_.sample_time_s)),
        controller_(
            make_controller(context(setup), settings(horizon, setup), *predictor_, *feedforward_)),
        robot_(scenario_.robot),
        sensor_(sensor_for(setup)),
        window_(static_cast<std::size_t>(controller_->horizon()) + 1) {
    input_.reference = window_;
    restart();
  }

  static control::PredictiveSettings settings(int horizon, const Setup& setup) {
    control::PredictiveSettings s = bench::track_settings(horizon, setup.optimizer);
    s.paper_learning_rate = setup.paper_learning_rate;
    s.max_iterations = setup.max_iterations;
    if (!setup.plan_limits) s.motion_limit_weight = 0.0;
    if (setup.tail_steps >= 0) s.tail_steps = setup.tail_steps;
    if (!setup.speed_terms) s.q_v = 0.0;
    return s;
  }
  /// `anpc track`'s context, without speed limits when the setup has no speed terms, behind the
  /// setup's sensor.
  static control::ControlContext context(const Setup& setup) {
    const control::ControlContext c = bench::track_context();
    return control::ControlContext::make(
        c.sample_time_s, c.limits, setup.speed_terms ? c.motion : control::MotionLimits::none(),
        c.nominal,
        estimation::EstimatorSettings::from_sensor(sensor_for(setup), c.sample_time_s, {}));
  }

  /// The controller of `settings`: RealTimeIteration for its optimiser, else
  /// PredictiveController.
  static std::unique_ptr<control::Controller> make_controller(
      const control::ControlContext& context, const control::PredictiveSettings& settings,
      control::Predictor& predictor, control::Feedforward& feedforward) {
    if (settings.optimizer == Optimizer::RealTimeIteration) {
      return std::make_unique<control::RealTimeIteration>(context, settings, predictor,
                                                          feedforward);
    }
    return std::make_unique<control::PredictiveController>(context, settings, predictor,
                                                           feedforward);
  }

  /// One sample of the loop.
  void sample() {
    if (k_ > kSamplesPerLap) restart();
    const double ts = scenario_.sample_time_s;
    const double t = k_ * ts;
    reference_.sample_window(k_, ts, window_);
    input_.t_s = t;
    input_.measured_pose = sensor_.measure(robot_.state().pose());
    controller_->step(input_, output_);
    input_.last_applied = robot_.step(output_.tau, ts);
    ++k_;
  }

  /// Restarts the lap and puts the predictor back as it was before any adaptation.
  void restore() {
    restore_identifier(*predictor_, *pristine_);
    restart();
  }
  control::Controller& controller() { return *controller_; }
  /// The controller as a PredictiveController, or as a RealTimeIteration (the setup's optimiser
  /// says which; std::bad_cast for the other).
  control::PredictiveController& predictive() {
    return dynamic_cast<control::PredictiveController&>(*controller_);
  }
  control::RealTimeIteration& real_time_iteration() {
    return dynamic_cast<control::RealTimeIteration&>(*controller_);
  }
  const control::ControlInput& input() const { return input_; }
  const control::ControlOutput& output() const { return output_; }

 private:
  static constexpr int kSamplesPerLap = 100;  // 50 s at Ts = 0.5 s

  void restart() {
    const Pose start = trajectory::Lemniscate::paper_initial_pose();
    robot_.reset({start.x(), start.y(), start.z(), 0.0, 0.0});
    controller_->reset(start);
    sensor_.reset(start);
    input_.last_applied.setZero();
    k_ = 0;
  }

  sim::Scenario scenario_;
  std::unique_ptr<control::Predictor> predictor_, pristine_;
  std::unique_ptr<control::Feedforward> feedforward_;
  std::unique_ptr<control::Controller> controller_;
  plant::Robot robot_;
  plant::PoseSensor sensor_;
  trajectory::Lemniscate reference_;
  std::vector<Pose> window_;
  control::ControlInput input_;
  control::ControlOutput output_;
  int k_ = 0;
};

/// What the step saw at one sample of a lap.
struct LapSample {
  control::ControlInput input;
  std::vector<Pose> window;
};

/// The inputs of the first closed-loop lap (101 samples) of `setup` at N = `horizon`, recorded
/// with Gauss-Newton (in closed loop with these weights gradient descent tracks to tens of
/// centimetres and the paper's optimiser loses the robot, docs/control.md), so that every
/// optimiser is timed on the same, sane inputs.
inline std::vector<LapSample> recorded_lap(int horizon, const Setup& setup) {
  std::vector<LapSample> lap(101);
  Setup recording = setup;
  recording.optimizer = Optimizer::GaussNewton;
  Loop loop(horizon, recording);
  for (LapSample& s : lap) {
    const Torques applied = loop.input().last_applied;
    loop.sample();
    // What the step saw: sample() fills the input, steps, then sets the torques applied.
    s.input = loop.input();
    s.input.last_applied = applied;
    s.window.assign(loop.input().reference.begin(), loop.input().reference.end());
  }
  return lap;
}

/// One step on a recorded sample (its window as the reference, as the loop gave it).
inline void step_on(LapSample& s, control::Controller& controller, control::ControlOutput& output) {
  s.input.reference = s.window;
  controller.step(s.input, output);
}

/// Times controller.step over the lap's inputs, without the plant, so that the CPU time is the
/// step's alone; restore() puts the controller back as at the lap's start, at each lap, so
/// every lap is the recorded one. Counter optimiser_iterations: per step.
template <typename Restore>
void time_lap(benchmark::State& state, std::vector<LapSample>& lap, control::Controller& controller,
              Restore restore) {
  control::ControlOutput output;
  double iterations = 0.0;
  std::size_t k = 0;
  for (auto _ : state) {
    if (k == lap.size()) k = 0;
    if (k == 0) restore();
    step_on(lap[k++], controller, output);
    iterations += output.iterations;
    benchmark::DoNotOptimize(output.tau.data());
  }
  state.counters["optimiser_iterations"] =
      benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}

/// As time_lap, but only the steps that continue a plan are timed: the lap's first, solved from
/// zero corrections after restore() (to convergence, by every optimiser), runs outside the
/// timing. What a robot's loop pays per sample once it runs; manual time (wall, steady clock).
template <typename Restore>
void time_lap_continuing(benchmark::State& state, std::vector<LapSample>& lap,
                         control::Controller& controller, Restore restore) {
  assert(lap.size() >= 2);  // the cold start and at least one timed step
  control::ControlOutput output;
  double iterations = 0.0;
  std::size_t k = 0;
  for (auto _ : state) {
    if (k == lap.size()) k = 0;
    if (k == 0) {
      restore();
      step_on(lap[k++], controller, output);
    }
    LapSample& s = lap[k++];
    const auto start = std::chrono::steady_clock::now();
    step_on(s, controller, output);
    const auto stop = std::chrono::steady_clock::now();
    iterations += output.iterations;
    benchmark::DoNotOptimize(output.tau.data());
    state.SetIterationTime(std::chrono::duration<double>(stop - start).count());
  }
  state.counters["optimiser_iterations"] =
      benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}

}  // namespace anpc::bench
