#include "peer_solvers.hpp"

#include <ceres/ceres.h>
#include <ceres/tiny_solver.h>
#include <ceres/tiny_solver_autodiff_function.h>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <array>
#include <cstring>
#include <stdexcept>
#include <string>

namespace anpc::peers {

std::string_view to_string(SolverKind kind) {
  switch (kind) {
    case SolverKind::CeresDocumented:
      return "ceres_documented";
    case SolverKind::CeresTuned:
      return "ceres_tuned";
    case SolverKind::TinySolver:
      return "tiny_solver";
    case SolverKind::Ipopt:
      return "ipopt";
  }
  return "unknown";
}

namespace {

/// The residuals as a Ceres cost functor (the problem is the sample's, set before each solve).
struct HorizonCost {
  const HorizonProblem* problem = nullptr;
  template <typename T>
  bool operator()(const T* u, T* r) const {
    return problem->residuals(u, r);
  }
  [[nodiscard]] int NumResiduals() const { return problem->residual_count; }  // TinySolver's
};

template <int P>
using HorizonCostFunction = ceres::AutoDiffCostFunction<HorizonCost, ceres::DYNAMIC, P>;

constexpr double kTight = 1e-12;
constexpr int kTightIterations = 500;

bool finite_result(const Eigen::VectorXd& u, double cost) {
  return u.allFinite() && std::isfinite(cost);
}

// Ceres Solver: one parameter block u and one residual block, kept from sample to sample (only
// the bounds and the start change).
template <int P>
class CeresSolver final : public Solver {
 public:
  CeresSolver(const HorizonProblem& problem, bool tuned, Stopping stopping) {
    functor_ = new HorizonCost{&problem};
    problem_.AddResidualBlock(new HorizonCostFunction<P>(functor_, problem.residual_count), nullptr,
                              x_.data());
    options_.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    if (tuned) options_.initial_trust_region_radius = 1e8;
    if (stopping == Stopping::Tight) {
      options_.function_tolerance = options_.parameter_tolerance = kTight;
      options_.gradient_tolerance = kTight;
      options_.max_num_iterations = kTightIterations;
    }
  }

  SolveResult solve(const HorizonProblem& problem, Eigen::VectorXd& u) override {
    functor_->problem = &problem;
    for (int i = 0; i < P; ++i) {
      if (std::isfinite(problem.lower[i]))
        problem_.SetParameterLowerBound(x_.data(), i, problem.lower[i]);
      if (std::isfinite(problem.upper[i]))
        problem_.SetParameterUpperBound(x_.data(), i, problem.upper[i]);
    }
    Eigen::Map<Eigen::Matrix<double, P, 1>>(x_.data()) = u;
    ceres::Solver::Summary summary;
    ceres::Solve(options_, &problem_, &summary);
    u = Eigen::Map<const Eigen::Matrix<double, P, 1>>(x_.data());
    return {summary.final_cost, summary.num_successful_steps + summary.num_unsuccessful_steps,
            summary.IsSolutionUsable() && finite_result(u, summary.final_cost),
            summary.termination_type == ceres::NO_CONVERGENCE};
  }

 private:
  std::array<double, P> x_{};
  HorizonCost* functor_ = nullptr;  // owned by the cost function, which problem_ owns
  ceres::Problem problem_;
  ceres::Solver::Options options_;
};

// ceres::TinySolver: dense Levenberg-Marquardt on fixed-size parameters, no bounds.
template <int P>
class TinySolverPeer final : public Solver {
 public:
  TinySolverPeer(const HorizonProblem& problem, Stopping stopping)
      : functor_{&problem}, function_(functor_) {
    solver_.options.initial_trust_region_radius = 1e8;
    if (stopping == Stopping::Tight) {
      solver_.options.function_tolerance = solver_.options.parameter_tolerance = kTight;
      solver_.options.gradient_tolerance = kTight;
      solver_.options.max_num_iterations = kTightIterations;
    }
  }

  SolveResult solve(const HorizonProblem& problem, Eigen::VectorXd& u) override {
    functor_.problem = &problem;
    Eigen::Matrix<double, P, 1> x = u;
    const auto& summary = solver_.Solve(function_, &x);
    u = x.cwiseMax(problem.lower).cwiseMin(problem.upper);
    const double cost = u == x ? summary.final_cost : problem.cost(u);
    return {cost, summary.iterations, finite_result(u, cost),
            summary.status == ceres::TinySolver<Function>::HIT_MAX_ITERATIONS};
  }

 private:
  using Function = ceres::TinySolverAutoDiffFunction<HorizonCost, Eigen::Dynamic, P>;
  HorizonCost functor_;
  Function function_;  // holds a reference to functor_
  ceres::TinySolver<Function> solver_;
};

// Ipopt's view of the problem: 2N bounded variables, no constraints, objective 1/2 |r|^2 with
// gradient J^T r and Hessian J^T J (the dense lower triangle), J by Ceres's automatic
// differentiation of the same functor.
template <int P>
class HorizonNlp final : public Ipopt::TNLP {
 public:
  using Index = Ipopt::Index;
  using Number = Ipopt::Number;

  explicit HorizonNlp(const HorizonProblem& problem)
      : functor_(new HorizonCost{&problem}),
        cost_(functor_, problem.residual_count),
        residuals_(problem.residual_count),
        jacobian_(problem.residual_count, P) {}

  void start(const HorizonProblem& problem, const Eigen::VectorXd& u) {
    functor_->problem = &problem;
    problem_ = &problem;
    start_ = u;
    solution_ = u;
    have_x_ = false;
  }
  [[nodiscard]] const Eigen::Matrix<double, P, 1>& solution() const { return solution_; }
  [[nodiscard]] double final_cost() const { return final_cost_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = P;
    m = 0;
    nnz_jac_g = 0;
    nnz_h_lag = P * (P + 1) / 2;
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index /*n*/, Number* x_l, Number* x_u, Index /*m*/, Number* /*g_l*/,
                       Number* /*g_u*/) override {
    // Ipopt's default nlp_lower/upper_bound_inf is -/+1e19: beyond it, no bound.
    for (int i = 0; i < P; ++i) {
      x_l[i] = std::max(problem_->lower[i], -2e19);
      x_u[i] = std::min(problem_->upper[i], 2e19);
    }
    return true;
  }
  bool get_starting_point(Index /*n*/, bool init_x, Number* x, bool /*init_z*/, Number* /*z_L*/,
                          Number* /*z_U*/, Index /*m*/, bool /*init_lambda*/,
                          Number* /*lambda*/) override {
    if (init_x) Eigen::Matrix<double, P, 1>::Map(x) = start_;
    return true;
  }
  bool eval_f(Index /*n*/, const Number* x, bool /*new_x*/, Number& obj_value) override {
    if (!evaluate(x)) return false;
    obj_value = 0.5 * residuals_.squaredNorm();
    return true;
  }
  bool eval_grad_f(Index /*n*/, const Number* x, bool /*new_x*/, Number* grad_f) override {
    if (!evaluate(x)) return false;
    Eigen::Matrix<double, P, 1>::Map(grad_f).noalias() = jacobian_.transpose() * residuals_;
    return true;
  }
  bool eval_g(Index /*n*/, const Number* /*x*/, bool /*new_x*/, Index /*m*/,
              Number* /*g*/) override {
    return true;
  }
  bool eval_jac_g(Index /*n*/, const Number* /*x*/, bool /*new_x*/, Index /*m*/, Index /*nele_jac*/,
                  Index* /*iRow*/, Index* /*jCol*/, Number* /*values*/) override {
    return true;
  }
  bool eval_h(Index /*n*/, const Number* x, bool /*new_x*/, Number obj_factor, Index /*m*/,
              const Number* /*lambda*/, bool /*new_lambda*/, Index /*nele_hess*/, Index* iRow,
              Index* jCol, Number* values) override {
    int k = 0;
    if (values == nullptr) {
      for (int a = 0; a < P; ++a) {
        for (int b = 0; b <= a; ++b, ++k) {
          iRow[k] = a;
          jCol[k] = b;
        }
      }
      return true;
    }
    if (!evaluate(x)) return false;
    for (int a = 0; a < P; ++a) {
      for (int b = 0; b <= a; ++b, ++k) {
        values[k] = obj_factor * jacobian_.col(a).dot(jacobian_.col(b));
      }
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn /*status*/, Index /*n*/, const Number* x,
                         const Number* /*z_L*/, const Number* /*z_U*/, Index /*m*/,
                         const Number* /*g*/, const Number* /*lambda*/, Number obj_value,
                         const Ipopt::IpoptData* /*ip_data*/,
                         Ipopt::IpoptCalculatedQuantities* /*ip_cq*/) override {
    solution_ = Eigen::Map<const Eigen::Matrix<double, P, 1>>(x);
    final_cost_ = obj_value;
  }

 private:
  // Residuals and Jacobian at x, unless they are x's already.
  bool evaluate(const Number* x) {
    if (have_x_ && std::memcmp(x, x_.data(), sizeof(double) * P) == 0) return true;
    std::memcpy(x_.data(), x, sizeof(double) * P);
    const double* parameters[] = {x_.data()};
    double* jacobians[] = {jacobian_.data()};
    have_x_ = cost_.Evaluate(parameters, residuals_.data(), jacobians);
    return have_x_ && residuals_.allFinite() && jacobian_.allFinite();
  }

  HorizonCost* functor_;  // owned by cost_
  HorizonCostFunction<P> cost_;
  const HorizonProblem* problem_ = nullptr;
  Eigen::Matrix<double, P, 1> start_, solution_;
  double final_cost_ = 0.0;
  std::array<double, P> x_{};
  bool have_x_ = false;
  Eigen::VectorXd residuals_;
  Eigen::Matrix<double, Eigen::Dynamic, P, Eigen::RowMajor> jacobian_;  // Ceres's layout
};

template <int P>
class IpoptSolver final : public Solver {
 public:
  explicit IpoptSolver(const HorizonProblem& problem)
      : nlp_(new HorizonNlp<P>(problem)), app_(IpoptApplicationFactory()) {
    app_->Options()->SetIntegerValue("print_level", 0);
    app_->Options()->SetStringValue("sb", "yes");  // no banner
    if (app_->Initialize() != Ipopt::Solve_Succeeded) {
      throw std::runtime_error("peers: Ipopt did not initialise");
    }
  }

  SolveResult solve(const HorizonProblem& problem, Eigen::VectorXd& u) override {
    nlp_->start(problem, u);
    const Ipopt::ApplicationReturnStatus status = app_->OptimizeTNLP(nlp_);
    u = nlp_->solution();
    const int iterations = IsValid(app_->Statistics()) ? app_->Statistics()->IterationCount() : 0;
    const bool solved =
        status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
    return {nlp_->final_cost(), iterations, solved && finite_result(u, nlp_->final_cost()),
            status == Ipopt::Maximum_Iterations_Exceeded};
  }

 private:
  Ipopt::SmartPtr<HorizonNlp<P>> nlp_;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app_;
};

template <int P>
std::unique_ptr<Solver> make_sized(SolverKind kind, const HorizonProblem& problem,
                                   Stopping stopping) {
  switch (kind) {
    case SolverKind::CeresDocumented:
      return std::make_unique<CeresSolver<P>>(problem, false, stopping);
    case SolverKind::CeresTuned:
      return std::make_unique<CeresSolver<P>>(problem, true, stopping);
    case SolverKind::TinySolver:
      return std::make_unique<TinySolverPeer<P>>(problem, stopping);
    case SolverKind::Ipopt:
      return std::make_unique<IpoptSolver<P>>(problem);
  }
  return nullptr;
}

}  // namespace

std::unique_ptr<Solver> make_solver(SolverKind kind, const HorizonProblem& problem,
                                    Stopping stopping) {
  switch (problem.horizon) {
    case 5:
      return make_sized<10>(kind, problem, stopping);
    case 10:
      return make_sized<20>(kind, problem, stopping);
    default:
      throw std::invalid_argument("peers: horizon " + std::to_string(problem.horizon) +
                                  " has no instantiation (5 or 10)");
  }
}

PeerController::PeerController(SolverKind kind, const control::ControlContext& context,
                               const control::PredictiveSettings& settings,
                               control::Predictor& predictor, control::Feedforward& feedforward,
                               Stopping stopping)
    : kind_(kind),
      inner_(context, settings, predictor, feedforward, *this),
      problem_(inner_, predictor),
      solver_(make_solver(kind, problem_, stopping)) {}

int PeerController::solve(control::HorizonProblem& problem, Eigen::VectorXd& u,
                          control::PredictiveDiagnostics& diagnostics,
                          std::chrono::steady_clock::time_point /*step_start*/) noexcept {
  problem_.load(problem);
  SolveResult result;
  try {
    result = solver_->solve(problem_, u);
  } catch (...) {
    result.ok = false;
  }
  diagnostics.final_cost = result.ok ? result.cost : std::numeric_limits<double>::quiet_NaN();
  return result.iterations;
}

}  // namespace anpc::peers
