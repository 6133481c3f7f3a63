// BM_PeerStep/<solver>/N: the control step with the optimisation done by another solver on the
// same problem (peer_solvers.hpp), the nominal predictor and the neural feedforward, replaying
// the same lap as BM_ControllerStep/gauss_newton_nominal/N: compare the two (docs/performance.md,
// "Other solvers on the same problem"). Each solver's warm start is its own last solution,
// shifted by one sample. Counter optimiser_iterations: the solver's iterations per step.
#include <benchmark/benchmark.h>

#include "../bench_loop.hpp"
#include "peer_solvers.hpp"

namespace {

using namespace anpc;
using namespace anpc::bench;
using peers::SolverKind;

void BM_PeerStep(benchmark::State& state, SolverKind kind) {
  const int horizon = static_cast<int>(state.range(0));
  const Setup setup{.predictor = PredictorKind::Nominal};
  std::vector<LapSample> lap = recorded_lap(horizon, setup);
  const double ts = sim::paper_lemniscate().sample_time_s;
  control::NominalPredictor predictor(nominal_settings(ts));
  const auto feedforward = make_feedforward(setup, ts);
  peers::PeerController peer(kind, Loop::settings(horizon, setup), predictor, *feedforward);
  time_lap(state, lap, peer, [&] { peer.reset(trajectory::Lemniscate::paper_initial_pose()); });
}
BENCHMARK_CAPTURE(BM_PeerStep, ceres_documented, SolverKind::CeresDocumented)->Arg(5)->Arg(10);
BENCHMARK_CAPTURE(BM_PeerStep, ceres_tuned, SolverKind::CeresTuned)->Arg(5)->Arg(10);
BENCHMARK_CAPTURE(BM_PeerStep, tiny_solver, SolverKind::TinySolver)->Arg(5)->Arg(10);
BENCHMARK_CAPTURE(BM_PeerStep, ipopt, SolverKind::Ipopt)->Arg(5)->Arg(10);

}  // namespace
