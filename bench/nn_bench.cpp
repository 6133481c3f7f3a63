// Benchmarks of the neural networks: the identifier's step and Jacobians, and the controller's
// MLP (the identifier's BPTT gradient: ident_bench.cpp).
#include <benchmark/benchmark.h>

#include "anpc/nn/elman.hpp"
#include "anpc/nn/mlp.hpp"

namespace {

// One forward step of the paper's 5-6-6-3 identifier, context update included.
void BM_IdentifierForward(benchmark::State& state) {
  const anpc::nn::ElmanNetwork net;
  anpc::nn::ElmanState s = net.make_state();
  const Eigen::VectorXd input{{0.01, 0.012, 0.75, -0.25, 1.57}};
  Eigen::VectorXd output(3);
  for (auto _ : state) {
    net.step(s, input, output);
    benchmark::DoNotOptimize(output.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_IdentifierForward);

// dO/dG at a step (3 x 5), the Jacobian of eqs. 69-74.
void BM_IdentifierJacobian(benchmark::State& state) {
  const anpc::nn::ElmanNetwork net;
  anpc::nn::ElmanState s = net.make_state();
  Eigen::VectorXd output(3);
  net.step(s, Eigen::VectorXd{{0.01, 0.012, 0.75, -0.25, 1.57}}, output);
  Eigen::MatrixXd jacobian(3, 5);
  for (auto _ : state) {
    net.d_output_d_input(s.hidden, jacobian);
    benchmark::DoNotOptimize(jacobian.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_IdentifierJacobian);

// All four step Jacobians (w.r.t. the inputs and the previous context), for a horizon.
void BM_IdentifierStepJacobians(benchmark::State& state) {
  const anpc::nn::ElmanNetwork net;
  anpc::nn::ElmanState s = net.make_state();
  Eigen::VectorXd output(3);
  net.step(s, Eigen::VectorXd{{0.01, 0.012, 0.75, -0.25, 1.57}}, output);
  anpc::nn::ElmanStepJacobians jacobians = net.make_step_jacobians();
  for (auto _ : state) {
    net.step_jacobians(s.hidden, jacobians);
    benchmark::DoNotOptimize(jacobians.d_next_context_d_context.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_IdentifierStepJacobians);

// One pass of the paper's 8-11-2 controller.
void BM_MlpForward(benchmark::State& state) {
  const anpc::nn::Mlp mlp;
  const Eigen::VectorXd input{{0.8, -0.2, 1.6, 0.75, -0.25, 1.57, 0.01, 0.012}};
  Eigen::VectorXd hidden(11), output(2);
  for (auto _ : state) {
    mlp.forward(input, hidden, output);
    benchmark::DoNotOptimize(output.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_MlpForward);

}  // namespace
