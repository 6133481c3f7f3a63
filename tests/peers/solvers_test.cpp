// The other solvers of bench/peers/ on the predictive controller's problem: the templated
// nominal and neural models and the residuals against the predictors' and the controller's
// (values and Jacobians, to 1e-12 and 1e-9), each solver's solution and cost against ours at
// every step of a closed-loop lap of the paper's lemniscate (from the same warm start), and each
// solver's closed-loop MSE against ours over that lap; on the nominal predictor and on the neural
// one (the identifier `anpc track` trains, adapting online at every sample).
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "../control/predictive_support.hpp"
#include "anpc/control/feedforward.hpp"
#include "anpc/control/nominal_predictor.hpp"
#include "anpc/ident/identifier.hpp"
#include "anpc/recipe/controller_spec.hpp"
#include "anpc/sim/closed_loop.hpp"
#include "anpc/sim/scenario.hpp"
#include "anpc_test/eigen_assert.hpp"
#include "horizon_problem.hpp"
#include "neural_step.hpp"
#include "peer_solvers.hpp"

namespace {

using namespace anpc;
using peers::SolverKind;

constexpr SolverKind kSolvers[] = {SolverKind::CeresDocumented, SolverKind::CeresTuned,
                                   SolverKind::TinySolver, SolverKind::Ipopt};

control::NominalPredictor::Settings nominal_settings(double ts_s) {
  return {plant::Parameters{}, ts_s, 2};
}

// `anpc track`'s controller (recipe::tuned_controller) on the paper's lemniscate at N.
recipe::ControllerSpec tuned_spec(int horizon, const sim::Scenario& scenario) {
  recipe::ControllerSpec spec = recipe::tuned_controller();
  spec.anpc.horizon = horizon;
  spec.apply_scenario(scenario);
  return spec;
}
control::PredictiveSettings tuned_settings(int horizon, const sim::Scenario& scenario) {
  return tuned_spec(horizon, scenario).anpc;
}
control::ControlContext tuned_context(const sim::Scenario& scenario) {
  return tuned_spec(5, scenario).context;
}

// The predictor the horizon is predicted through.
enum class Model { Nominal, Neural };
const char* to_string(Model m) { return m == Model::Nominal ? "nominal" : "neural"; }

// The identifier `anpc track` trains without --model, trained once.
const ident::IdentifierModel& trained_identifier() {
  static const ident::IdentifierModel model = anpc_test::trained_identifier();
  return model;
}

// The recipe's online adaptation of the identifier without its dead zone, so that every sample
// adapts the weights (as the benchmarks' Setup does): behind the recipe's 3 mm zone no sample of
// this lap would, and the weights the peers read would stay the trained ones.
ident::AdaptationSettings adapting_every_sample(const sim::Scenario& s) {
  ident::AdaptationSettings adaptation = tuned_spec(5, s).adaptation;
  adaptation.dead_zone_m = 0.0;
  return adaptation;
}

// One closed-loop run of the lemniscate with a controller made of the nominal predictor, or the
// neural one adapting online, and the model-inverse feedforward.
struct Rig {
  Rig(const sim::Scenario& s, Model m)
      : predictor(m == Model::Nominal ? std::unique_ptr<control::Predictor>(
                                            std::make_unique<control::NominalPredictor>(
                                                nominal_settings(s.sample_time_s)))
                                      : std::make_unique<ident::PostureIdentifier>(
                                            trained_identifier(), adapting_every_sample(s))),
        feedforward(plant::Parameters{}, s.sample_time_s) {}
  std::unique_ptr<control::Predictor> predictor;
  control::ModelInverseFeedforward feedforward;
};

sim::RunResult run(const sim::Scenario& scenario, control::Controller& controller) {
  const auto reference = sim::make_trajectory(scenario.trajectory);
  return sim::run_closed_loop(sim::closed_loop_settings(scenario, *reference), *reference,
                              controller);
}

// Our controller in the loop; after each of its steps, `check` sees it with the warm start the
// step began from (the last solution shifted by one sample and projected, as set_up_horizon).
template <typename Check>
class Probe final : public control::Controller {
 public:
  Probe(control::PredictiveController& c, const control::Predictor& predictor, Check check)
      : c_(c), problem_(c, predictor), check_(check) {}
  void reset(const Pose& p) override {
    c_.reset(p);
    first_ = true;
  }
  Status step(const control::ControlInput& input,
              control::ControlOutput& output) noexcept override {
    Eigen::VectorXd warm = c_.corrections();
    const int n = c_.settings().horizon;
    for (int i = 0; i + 1 < n; ++i) warm.segment<2>(2 * i) = warm.segment<2>(2 * i + 2);
    if (first_ || !warm.allFinite()) warm.setZero();
    first_ = false;
    const Status status = c_.step(input, output);
    problem_.load(c_.problem());
    warm = warm.cwiseMax(problem_.lower).cwiseMin(problem_.upper);
    check_(c_, problem_, warm, output);
    return status;
  }
  [[nodiscard]] int horizon() const override { return c_.horizon(); }
  [[nodiscard]] std::string_view name() const override { return "probe"; }

 private:
  control::PredictiveController& c_;
  peers::HorizonProblem problem_;
  Check check_;
  bool first_ = true;
};

template <typename Check>
sim::RunResult run_ours_with(Model model, int horizon, Check check) {
  const sim::Scenario scenario = sim::paper_lemniscate();
  Rig rig(scenario, model);
  control::PredictiveController ours(tuned_context(scenario), tuned_settings(horizon, scenario),
                                     *rig.predictor, rig.feedforward);
  Probe<Check> probe(ours, *rig.predictor, check);
  return run(scenario, probe);
}

TEST(PeersNominalStep, IsThePredictorsStepAndItsJacobians) {
  const control::NominalPredictor predictor(nominal_settings(0.5));
  const peers::NominalModel model = peers::NominalModel::of(predictor);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  using Jet = ceres::Jet<double, 7>;  // derivatives with respect to (z, tau)
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd z(5);
    z << 2 * u(rng), 2 * u(rng), 10 * u(rng), u(rng), 3 * u(rng);
    const Torques tau(0.2 * u(rng), 0.2 * u(rng));
    Eigen::VectorXd next(5);
    Eigen::MatrixXd a(5, 5), b(5, 2);
    predictor.step(z, tau, next, &a, &b);
    std::array<Jet, 5> zj, next_j;
    for (int k = 0; k < 5; ++k) zj[k] = Jet(z[k], k);
    peers::nominal_step(model, zj.data(), Jet(tau.x(), 5), Jet(tau.y(), 6), next_j.data());
    Eigen::VectorXd value(5);
    Eigen::MatrixXd jacobian(5, 7);
    for (int k = 0; k < 5; ++k) {
      value[k] = next_j[k].a;
      jacobian.row(k) = next_j[k].v.transpose();
    }
    ASSERT_MATRIX_NEAR(value, next, 1e-12);
    ASSERT_MATRIX_NEAR(jacobian.leftCols(5), a, 1e-12);
    ASSERT_MATRIX_NEAR(jacobian.rightCols(2), b, 1e-12);
  }
}

// The templated neural step is the identifier's (PostureIdentifier::step) and its Jacobians
// are the identifier's tangent step (step_sensitivity with the identity as the directions, and
// its dF/dtau), at the states of a closed-loop lap: the present state of each sample and the
// states our solution predicts over its horizon and tail (with the weights as adapted so far).
TEST(PeersNeuralStep, IsTheIdentifiersStepAndItsJacobians) {
  int checked = 0;
  (void)run_ours_with(
      Model::Neural, 5,
      [&](control::PredictiveController& c, const peers::HorizonProblem& problem,
          const Eigen::VectorXd& /*warm*/, const control::ControlOutput& /*output*/) {
        ASSERT_TRUE(problem.neural.has_value());
        const peers::NeuralModel& model = *problem.neural;
        const ident::PostureIdentifier identifier(*model.model);
        const int n = model.state_size();
        ASSERT_EQ(n, identifier.state_size());
        using Jet = ceres::Jet<double, peers::NeuralModel::kMaxState + 2>;  // (z, tau)
        ASSERT_LE(n + 2, Jet::DIMENSION);
        const Eigen::VectorXd& u = c.corrections();
        Eigen::VectorXd z = problem.z0, next(n), directed(n);
        const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(n, n);
        Eigen::MatrixXd d_next_d_state(n, n), d_next_d_tau(n, 2);
        for (int i = 0; i < problem.steps; ++i) {
          const auto k = static_cast<std::size_t>(i);
          const Torques tau = i < problem.horizon
                                  ? Torques(problem.tau_ref[k] + u.segment<2>(2 * i))
                                  : problem.tau_ref[k];
          identifier.step(z, tau, next, nullptr, nullptr);
          identifier.step_sensitivity(z, tau, directed, identity, d_next_d_state, &d_next_d_tau);
          std::vector<double> value(static_cast<std::size_t>(n));
          peers::neural_step(model, z.data(), tau.x(), tau.y(), value.data());
          std::vector<Jet> zj(static_cast<std::size_t>(n)), next_j(static_cast<std::size_t>(n));
          for (int a = 0; a < n; ++a) zj[static_cast<std::size_t>(a)] = Jet(z[a], a);
          peers::neural_step(model, zj.data(), Jet(tau.x(), n), Jet(tau.y(), n + 1), next_j.data());
          Eigen::MatrixXd jacobian(n, n + 2);
          for (int a = 0; a < n; ++a) {
            jacobian.row(a) = next_j[static_cast<std::size_t>(a)].v.head(n + 2).transpose();
          }
          ASSERT_MATRIX_NEAR(Eigen::Map<const Eigen::VectorXd>(value.data(), n), next, 1e-12);
          ASSERT_MATRIX_NEAR(jacobian.leftCols(n), d_next_d_state, 1e-9);
          ASSERT_MATRIX_NEAR(jacobian.rightCols(2), d_next_d_tau, 1e-9);
          z = next;
          ++checked;
        }
      });
  EXPECT_EQ(checked, 101 * 7);  // N + 2 tail samples at each of the lap's steps
}

// Only the default form is templated: the others are refused when the model is read.
TEST(PeersNeuralStep, RefusesTheOtherForms) {
  for (const auto& [form, coordinates] :
       {std::pair{ident::ModelForm::Paper, ident::IncrementCoordinates::Arc},
        std::pair{ident::ModelForm::Increment, ident::IncrementCoordinates::RobotFrame}}) {
    const auto untrained = ident::IdentifierModel::untrained(form, coordinates, 6, true, 0.5, 1);
    EXPECT_THROW((void)peers::NeuralModel::of(untrained), std::invalid_argument);
  }
  const auto wide = ident::IdentifierModel::untrained(
      ident::ModelForm::Increment, ident::IncrementCoordinates::Arc,
      peers::NeuralModel::kMaxHidden + 1, true, 0.5, 1);
  EXPECT_THROW((void)peers::NeuralModel::of(wide), std::invalid_argument);
  const auto fits = ident::IdentifierModel::untrained(
      ident::ModelForm::Increment, ident::IncrementCoordinates::Arc, 6, true, 0.5, 1);
  EXPECT_EQ(peers::NeuralModel::of(fits).state_size(), 14);
}

// The templated residuals are the controller's, with its Jacobian, at every step of the lap
// (at its solution, where the speed limits' rows are on or off as in the run), through either
// predictor.
TEST(PeersHorizonProblem, ResidualsAndJacobianAreTheControllers) {
  for (const auto& [model, horizon] : {std::pair{Model::Nominal, 5}, std::pair{Model::Nominal, 10},
                                       std::pair{Model::Neural, 5}, std::pair{Model::Neural, 10}}) {
    int checked = 0;
    (void)run_ours_with(
        model, horizon,
        [&](control::PredictiveController& c, const peers::HorizonProblem& problem,
            const Eigen::VectorXd& /*warm*/, const control::ControlOutput& /*output*/) {
          const Eigen::VectorXd u = c.corrections();
          const double cost = c.problem().evaluate(u, control::HorizonProblem::Derivatives::Full);
          const int p = 2 * horizon;
          using Jet = ceres::Jet<double, 20>;
          std::vector<Jet> uj(static_cast<std::size_t>(p));
          for (int a = 0; a < p; ++a) uj[static_cast<std::size_t>(a)] = Jet(u[a], a);
          std::vector<Jet> r(static_cast<std::size_t>(problem.residual_count));
          ASSERT_TRUE(problem.residuals(uj.data(), r.data()));
          Eigen::VectorXd value(problem.residual_count);
          Eigen::MatrixXd jacobian(problem.residual_count, p);
          for (int k = 0; k < problem.residual_count; ++k) {
            value[k] = r[static_cast<std::size_t>(k)].a;
            jacobian.row(k) = r[static_cast<std::size_t>(k)].v.head(p).transpose();
          }
          ASSERT_MATRIX_NEAR(value, c.problem().residuals(), 1e-12);
          ASSERT_MATRIX_NEAR(jacobian, c.problem().residual_jacobian(), 1e-9);
          EXPECT_NEAR(problem.cost(u), cost, 1e-12 * (1.0 + cost));
          ++checked;
        });
    EXPECT_EQ(checked, 101) << to_string(model) << ", N = " << horizon;
  }
}

// How far a solver's solutions are from ours over a lap, from the same warm starts, at the
// steps where it did not stop on its iteration limit; and at how many steps it did.
struct Agreement {
  double max_correction_difference = 0.0;  // [N m]
  double max_relative_cost_difference = 0.0;
  int iteration_limit_steps = 0;
  int first_limited_step = -1;
};

Agreement agreement_over_lap(Model model, SolverKind kind, int horizon, peers::Stopping stopping) {
  std::unique_ptr<peers::Solver> solver;
  Agreement a;
  int step = 0;
  (void)run_ours_with(model, horizon,
                      [&](control::PredictiveController& c, const peers::HorizonProblem& problem,
                          const Eigen::VectorXd& warm, const control::ControlOutput& output) {
                        if (!solver) solver = peers::make_solver(kind, problem, stopping);
                        Eigen::VectorXd u = warm;
                        const peers::SolveResult result = solver->solve(problem, u);
                        EXPECT_TRUE(result.ok) << to_string(kind) << " at step " << step;
                        if (result.iteration_limit) {
                          if (a.iteration_limit_steps++ == 0) a.first_limited_step = step;
                        } else {
                          a.max_correction_difference =
                              std::max(a.max_correction_difference,
                                       (u - c.corrections()).cwiseAbs().maxCoeff());
                          a.max_relative_cost_difference =
                              std::max(a.max_relative_cost_difference,
                                       std::abs(problem.cost(u) - output.cost) / output.cost);
                        }
                        ++step;
                      });
  std::printf(
      "%-17s %-7s N = %2d, %s stopping: max |u - ours| %.2e N m, max relative cost difference "
      "%.2e, %d steps on the iteration limit (first %d)\n",
      std::string(to_string(kind)).c_str(), to_string(model), horizon,
      stopping == peers::Stopping::Tight ? "tight" : "default", a.max_correction_difference,
      a.max_relative_cost_difference, a.iteration_limit_steps, a.first_limited_step);
  return a;
}

constexpr Model kModels[] = {Model::Nominal, Model::Neural};

std::string describe(SolverKind kind, Model model, int horizon) {
  return std::string(to_string(kind)) + ", " + to_string(model) +
         ", N = " + std::to_string(horizon);
}

// At tight tolerances each solver, from the same warm start as ours, reaches our solution at
// every step of the lap, through either predictor: within 1e-5 N m per correction and 1e-8
// relative in cost (on the neural predictor 2.5e-6 N m and 2.1e-11 at most: ours stops within
// that of the minimum the four agree on).
TEST(PeersSolvers, TightReachOurSolutionAtEveryStepOfALap) {
  for (const Model model : kModels) {
    for (const int horizon : {5, 10}) {
      for (const SolverKind kind : kSolvers) {
        const Agreement a = agreement_over_lap(model, kind, horizon, peers::Stopping::Tight);
        const std::string what = describe(kind, model, horizon);
        EXPECT_EQ(a.iteration_limit_steps, 0) << what;
        EXPECT_LE(a.max_correction_difference, 1e-5) << what;
        EXPECT_LE(a.max_relative_cost_difference, 1e-8) << what;
      }
    }
  }
}

// At their default tolerances (the benchmarks'), where they do not stop on their iteration
// limit: within 1e-3 N m and 2e-6 relative in cost (Ceres stops when an iteration lowers the
// cost by less than 1e-6 of it; ours at 1e-9). On the nominal predictor the iteration limit (50)
// is reached at most at the lap's cold start (step 0, from u = 0): at N = 10 by the two solvers
// that start from the radius 1e8, where ours takes 11 iterations. On the neural predictor it is
// never reached.
TEST(PeersSolvers, DefaultsReachOurSolutionToTheirTolerance) {
  for (const Model model : kModels) {
    for (const int horizon : {5, 10}) {
      for (const SolverKind kind : kSolvers) {
        const Agreement a = agreement_over_lap(model, kind, horizon, peers::Stopping::Defaults);
        const std::string what = describe(kind, model, horizon);
        EXPECT_LE(a.max_correction_difference, 1e-3) << what;
        EXPECT_LE(a.max_relative_cost_difference, 2e-6) << what;
        EXPECT_LE(a.iteration_limit_steps, model == Model::Nominal ? 1 : 0) << what;
        if (a.iteration_limit_steps > 0) {
          EXPECT_EQ(a.first_limited_step, 0) << what;
        }
      }
    }
  }
}

// The closed-loop MSE of x, y and theta over the lap with each solver, warm-started from its
// own last solution, and ours.
Pose closed_loop_mse(Model model, int horizon, std::optional<SolverKind> kind,
                     peers::Stopping stopping) {
  const sim::Scenario scenario = sim::paper_lemniscate();
  Rig rig(scenario, model);
  const control::PredictiveSettings settings = tuned_settings(horizon, scenario);
  std::unique_ptr<control::Controller> controller;
  if (kind) {
    controller = std::make_unique<peers::PeerController>(*kind, tuned_context(scenario), settings,
                                                         *rig.predictor, rig.feedforward, stopping);
  } else {
    controller = std::make_unique<control::PredictiveController>(tuned_context(scenario), settings,
                                                                 *rig.predictor, rig.feedforward);
  }
  const sim::RunResult result = run(scenario, *controller);
  EXPECT_FALSE(result.metrics.lost.has_value());
  if (const auto* identifier = dynamic_cast<const ident::PostureIdentifier*>(rig.predictor.get())) {
    EXPECT_GT(identifier->adaptation_updates(), 0);  // the weights changed along the lap
  }
  return result.metrics.mse;
}

// At tight tolerances, each solver's closed-loop MSE equals ours to four significant digits
// (relative difference <= 5e-5), and so does Ipopt's at its defaults, through either predictor.
// At their defaults the Levenberg-Marquardt solvers' MSE is printed, not checked: on the nominal
// predictor at N = 5 within 2.2e-3 relative, at N = 10 far off for the two that miss the cold
// start (above); on the neural one within 1.8e-3 at N = 5 and 1.3e-4 at N = 10.
TEST(PeersSolvers, ClosedLoopMseIsOursToFourDigits) {
  for (const Model model : kModels) {
    for (const int horizon : {5, 10}) {
      const Pose ours = closed_loop_mse(model, horizon, std::nullopt, peers::Stopping::Tight);
      for (const peers::Stopping stopping : {peers::Stopping::Tight, peers::Stopping::Defaults}) {
        for (const SolverKind kind : kSolvers) {
          const Pose mse = closed_loop_mse(model, horizon, kind, stopping);
          const Pose relative = (mse - ours).cwiseQuotient(ours).cwiseAbs();
          if (stopping == peers::Stopping::Tight || kind == SolverKind::Ipopt) {
            EXPECT_LE(relative.maxCoeff(), 5e-5) << describe(kind, model, horizon);
          }
          std::printf(
              "%-17s %-7s N = %2d, %s stopping: MSE %.5e %.5e %.5e, relative to ours %.1e %.1e "
              "%.1e\n",
              std::string(to_string(kind)).c_str(), to_string(model), horizon,
              stopping == peers::Stopping::Tight ? "tight" : "default", mse[0], mse[1], mse[2],
              relative[0], relative[1], relative[2]);
        }
      }
    }
  }
}

}  // namespace
