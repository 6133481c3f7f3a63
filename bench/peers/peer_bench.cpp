// BM_PeerStep/<solver>/N: the control step with the optimisation done by another solver on the
// same problem (peer_solvers.hpp), the nominal predictor and the neural feedforward, replaying
// the same lap as BM_ControllerStep/gauss_newton_nominal/N: compare the two (docs/performance.md,
// "Other solvers on the same problem").
// BM_PeerStep/<solver>_neural/N: the same on the neural predictor adapting online, replaying the
// same lap as BM_ControllerStep/gauss_newton/N (the whole step of Setup{}): the estimate and the
// adaptation are ours, only the solve is the other solver's.
// BM_PeerStep/<solver>_neural_estimator/5: the same behind the EKF and a noisy pose (Setup's
// ekf), beside BM_ControllerStep/gauss_newton_estimator/5.
// Each solver's warm start is its own last solution, shifted by one sample. Counter
// optimiser_iterations: the solver's iterations per step.
#include <benchmark/benchmark.h>

#include <string>
#include <utility>

#include "../bench_loop.hpp"
#include "peer_solvers.hpp"

namespace {

using namespace anpc;
using namespace anpc::bench;
using peers::SolverKind;

void BM_PeerStep(benchmark::State& state, SolverKind kind, const Setup& setup) {
  const int horizon = static_cast<int>(state.range(0));
  std::vector<LapSample> lap = recorded_lap(horizon, setup);
  const double ts = sim::paper_lemniscate().sample_time_s;
  const auto predictor = make_predictor(setup, ts);
  const auto pristine = make_predictor(setup, ts);
  const auto feedforward = make_feedforward(setup, ts);
  peers::PeerController peer(kind, Loop::context(setup), Loop::settings(horizon, setup), *predictor,
                             *feedforward);
  // As Loop::restore: at each lap the identifier is put back as trained, then the loop restarts.
  time_lap(state, lap, peer, [&] {
    restore_identifier(*predictor, *pristine);
    peer.reset(trajectory::Lemniscate::paper_initial_pose());
  });
}
// BM_PeerStep/<solver>/N and BM_PeerStep/<solver>_neural/N, N in {5, 10}; two more variants.
const bool registered = [] {
  for (const PredictorKind predictor : {PredictorKind::Nominal, PredictorKind::Neural}) {
    for (const SolverKind kind : {SolverKind::CeresDocumented, SolverKind::CeresTuned,
                                  SolverKind::TinySolver, SolverKind::Ipopt}) {
      const std::string name = "BM_PeerStep/" + std::string(peers::to_string(kind)) +
                               (predictor == PredictorKind::Neural ? "_neural" : "");
      benchmark::RegisterBenchmark(name.c_str(), BM_PeerStep, kind, Setup{.predictor = predictor})
          ->Arg(5)
          ->Arg(10);
    }
  }
  // Behind the EKF, and without the tail samples (beside BM_ControllerStep/gauss_newton_no_tail/5).
  const std::pair<const char*, Setup> variants[] = {{"_neural_estimator", Setup{.ekf = true}},
                                                    {"_neural_no_tail", Setup{.tail_steps = 0}}};
  for (const auto& [suffix, setup] : variants) {
    for (const SolverKind kind : {SolverKind::CeresDocumented, SolverKind::TinySolver}) {
      const std::string name = "BM_PeerStep/" + std::string(peers::to_string(kind)) + suffix;
      benchmark::RegisterBenchmark(name.c_str(), BM_PeerStep, kind, setup)->Arg(5);
    }
  }
  return true;
}();

}  // namespace
