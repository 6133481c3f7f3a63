// The paper's lemniscate at N = 5 with the tuned controller, through the library alone: the
// numbers `anpc track --scenario lemniscate` prints (tests/cli/library_example_test.cpp checks
// them line by line).
#include <cstdio>

#include "anpc/recipe/run.hpp"

int main() {
  const anpc::sim::Scenario scenario = anpc::sim::paper_lemniscate();
  anpc::recipe::ControllerSpec spec = anpc::recipe::tuned_controller();
  spec.anpc.horizon = 5;
  // Trains the identifier and the feedforward through it, then tracks (about 3 s).
  const anpc::recipe::Run result = anpc::recipe::run(scenario, spec);
  const anpc::sim::Metrics& m = result.run.metrics;
  const auto row = [](const char* label, const anpc::Pose& p) {
    std::printf("  %-34s %10.5f %10.5f %10.5f\n", label, p.x(), p.y(), p.z());
  };
  row("MSE, all samples (m^2, rad^2)", m.mse);
  row("RMS after 10 s (m, rad)", m.rms_after_transient);
  row("max |error| after transient", m.max_abs_error_after_transient);
  std::printf("  control effort %.4g N^2 m^2\n", m.control_effort);
  return m.lost ? 3 : 0;
}
