#pragma once
// A HorizonSolver for the tests and benchmarks that look at a step's horizon problem: it records
// the warm start each step hands it and either solves with the controller's own optimiser or, when
// set_up_only, returns the warm start (the step then applies it), so that a step only estimates
// and sets the problem up. Through the public interface alone (horizon_problem.hpp).

#include <Eigen/Core>
#include <chrono>
#include <memory>

#include "anpc/control/horizon_problem.hpp"
#include "anpc/control/predictive_controller.hpp"

namespace anpc_test {

class ProbeSolver final : public anpc::control::HorizonSolver {
 public:
  ProbeSolver(const anpc::control::PredictiveSettings& settings,
              const anpc::control::Predictor& predictor)
      : inner_(anpc::control::make_horizon_solver(settings, predictor)) {}
  int solve(anpc::control::HorizonProblem& problem, Eigen::VectorXd& u,
            anpc::control::PredictiveDiagnostics& diagnostics,
            std::chrono::steady_clock::time_point start) noexcept override {
    warm_start = u;
    if (!set_up_only) return inner_->solve(problem, u, diagnostics, start);
    diagnostics.initial_cost = diagnostics.final_cost =
        problem.evaluate(u, anpc::control::HorizonProblem::Derivatives::None);
    return 0;
  }
  /// Solve nothing: the step's plan is its warm start.
  bool set_up_only = false;
  /// The warm start of the last step (the last plan moved on by a sample, projected).
  Eigen::VectorXd warm_start;

 private:
  std::unique_ptr<anpc::control::HorizonSolver> inner_;
};

/// A PredictiveController optimising through a ProbeSolver: set_up() is a step that stops after
/// the set-up; the rest is the controller's (controller(), or the calls forwarded below).
class ProbedController {
 public:
  ProbedController(const anpc::control::ControlContext& context,
                   const anpc::control::PredictiveSettings& settings,
                   anpc::control::Predictor& predictor, anpc::control::Feedforward& feedforward)
      : probe_(settings, predictor),
        controller_(context, settings, predictor, feedforward, probe_) {}

  /// A step that estimates the present state and sets the horizon up for `input`, and applies
  /// the warm start: afterwards problem() is the step's and corrections() its warm start.
  void set_up(const anpc::control::ControlInput& input) {
    probe_.set_up_only = true;
    anpc::control::ControlOutput unused;
    (void)controller_.step(input, unused);
    probe_.set_up_only = false;
  }
  anpc::Status step(const anpc::control::ControlInput& input,
                    anpc::control::ControlOutput& output) noexcept {
    return controller_.step(input, output);
  }
  void reset(const anpc::Pose& pose) { controller_.reset(pose); }
  [[nodiscard]] int horizon() const { return controller_.horizon(); }
  [[nodiscard]] int stride() const { return controller_.stride(); }
  [[nodiscard]] int prediction_steps() const { return controller_.prediction_steps(); }
  [[nodiscard]] const anpc::control::ControlContext& context() const {
    return controller_.context();
  }
  [[nodiscard]] const anpc::control::PredictiveSettings& settings() const {
    return controller_.settings();
  }
  [[nodiscard]] const anpc::control::PredictiveDiagnostics& diagnostics() const {
    return controller_.diagnostics();
  }
  [[nodiscard]] anpc::control::HorizonProblem& problem() { return controller_.problem(); }
  [[nodiscard]] const Eigen::VectorXd& corrections() const { return controller_.corrections(); }
  /// The warm start of the last step.
  [[nodiscard]] const Eigen::VectorXd& warm_start() const { return probe_.warm_start; }
  [[nodiscard]] anpc::control::PredictiveController& controller() { return controller_; }

 private:
  ProbeSolver probe_;
  anpc::control::PredictiveController controller_;
};

}  // namespace anpc_test
