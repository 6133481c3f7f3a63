// Identification costs: offline training on the paper's schedule (125 samples, gradient descent
// at 0.1, 3244 + 294 epochs, the paper's form) and the default (Levenberg-Marquardt, increment
// form, 1000 samples), one loss and BPTT gradient of the training rollout, and one predictor step
// with its Jacobians (what the controller pays per predicted sample).
#include <benchmark/benchmark.h>

#include "anpc/ident/identifier.hpp"
#include "anpc/ident/rollout.hpp"
#include "anpc/ident/training.hpp"

namespace {
using namespace anpc;
using namespace anpc::ident;

IdentificationData data(int samples, std::uint64_t seed) {
  DataSettings s;
  s.samples = samples;
  s.seed = seed;
  return generate_data(s);
}

void BM_OfflineIdentification(benchmark::State& state) {
  const IdentificationData training = data(125, 1), validation = data(125, validation_seed(1));
  const TrainingSettings s = TrainingSettings::paper();
  for (auto _ : state) benchmark::DoNotOptimize(train(training, validation, s).model);
}
BENCHMARK(BM_OfflineIdentification)->Unit(benchmark::kMillisecond);

void BM_OfflineIdentificationDefault(benchmark::State& state) {
  const IdentificationData training = data(1000, 1), validation = data(1000, validation_seed(1));
  const TrainingSettings s;
  for (auto _ : state) benchmark::DoNotOptimize(train(training, validation, s).model);
}
BENCHMARK(BM_OfflineIdentificationDefault)->Unit(benchmark::kMillisecond)->Iterations(1);

// Loss and full BPTT gradient over the paper's 125 training patterns, parallel configuration,
// the paper's form.
void BM_RolloutGradient125(benchmark::State& state) {
  const IdentifierModel model =
      IdentifierModel::untrained(ModelForm::Paper, IncrementCoordinates::Arc, 6, false, 0.5, 1);
  const PreparedSet set = prepare(data(125, 1), model.form, model.coordinates);
  Rollout rollout(model, set.samples());
  const Eigen::VectorXd context = Eigen::VectorXd::Zero(model.network.hidden());
  Eigen::VectorXd gradient(model.network.parameter_count());
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        rollout.run(model, set, 0, set.samples(), Configuration::Parallel, context, &gradient));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_RolloutGradient125);

void BM_IdentifierStep(benchmark::State& state) {
  TrainingSettings s;
  s.series_parallel.epochs = 2;
  s.parallel.epochs = 1;
  const PostureIdentifier id(train(data(200, 1), data(100, 2), s).model);
  const int n = id.state_size();
  Eigen::VectorXd z = Eigen::VectorXd::Zero(n), z_next(n);
  z.head<3>() << 0.5, 0.2, 0.3;
  Eigen::MatrixXd d_state(n, n), d_tau(n, 2);
  for (auto _ : state) {
    id.step(z, {0.01, 0.02}, z_next, &d_state, &d_tau);
    benchmark::DoNotOptimize(z_next.data());
    benchmark::DoNotOptimize(d_state.data());
  }
}
BENCHMARK(BM_IdentifierStep);

}  // namespace
