#include "horizon_problem.hpp"

#include <limits>
#include <stdexcept>

#include "anpc/control/horizon_problem.hpp"
#include "anpc/ident/identifier.hpp"

namespace anpc::peers {

NominalModel NominalModel::of(const control::NominalPredictor& predictor) {
  const control::NominalPredictor::Settings& s = predictor.settings();
  return {s.parameters.linear_gain(), s.parameters.angular_gain(), s.sample_time_s, s.panels};
}

HorizonProblem::HorizonProblem(const control::PredictiveController& controller,
                               const NominalModel& nominal)
    : HorizonProblem(controller, nominal, std::nullopt) {}

HorizonProblem::HorizonProblem(const control::PredictiveController& controller,
                               const NeuralModel& neural_model)
    : HorizonProblem(controller, NominalModel{}, neural_model) {}

namespace {

HorizonProblem through(const control::PredictiveController& controller,
                       const control::Predictor& predictor) {
  if (const auto* nominal = dynamic_cast<const control::NominalPredictor*>(&predictor)) {
    return {controller, NominalModel::of(*nominal)};
  }
  if (const auto* identifier = dynamic_cast<const ident::PostureIdentifier*>(&predictor)) {
    return {controller, NeuralModel::of(identifier->model())};
  }
  throw std::invalid_argument(
      "peers: the horizon problem is templated on the nominal and the neural predictors only");
}

}  // namespace

HorizonProblem::HorizonProblem(const control::PredictiveController& controller,
                               const control::Predictor& predictor)
    : HorizonProblem(through(controller, predictor)) {}

HorizonProblem::HorizonProblem(const control::PredictiveController& controller,
                               const NominalModel& nominal,
                               const std::optional<NeuralModel>& neural_model)
    : model(nominal), neural(neural_model) {
  const control::PredictiveSettings& s = controller.settings();
  horizon = s.horizon;
  state_size = neural ? neural->state_size() : 5;
  sample_time_s = controller.context().sample_time_s;
  z0 = Eigen::VectorXd::Zero(state_size);
  steps = controller.prediction_steps();
  speed_row = controller.problem().speed_rows();
  limit_row = controller.problem().limit_rows();
  rows_per_sample = controller.problem().rows_per_sample();
  residual_count = controller.problem().residual_count();
  sq_q = std::sqrt(s.q);
  sq_q_theta = std::sqrt(s.q_theta);
  sq_r = std::sqrt(s.r);
  sq_r_rate = std::sqrt(s.r_rate);
  sq_speed_full = {std::sqrt(s.q_v), std::sqrt(s.q_omega)};
  sq_speed = sq_speed_full;
  sq_limit = std::sqrt(s.motion_limit_weight);
  const control::MotionLimits& motion = controller.context().motion;
  high = {motion.max_speed_mps, motion.max_angular_speed_radps};
  low = {-motion.max_reverse_speed_mps, -motion.max_angular_speed_radps};
  tau_ref.assign(static_cast<std::size_t>(steps), Torques::Zero());
  reference.assign(static_cast<std::size_t>(steps) + 1, Pose::Zero());
  reference_speed.assign(static_cast<std::size_t>(steps), Eigen::Vector2d::Zero());
  lower.setConstant(2 * horizon, -std::numeric_limits<double>::infinity());
  upper.setConstant(2 * horizon, std::numeric_limits<double>::infinity());
}

void HorizonProblem::load(const control::HorizonProblem& problem) {
  z0 = problem.present_state();
  tau_ref = problem.reference_torques();
  reference = problem.reference();
  reference_speed = problem.reference_speed();
  sq_speed = std::sqrt(problem.speed_weight_scale()) * sq_speed_full;
  theta_branch = problem.theta_branch();
  last_applied = problem.last_applied();
  lower = problem.lower_bounds();
  upper = problem.upper_bounds();
}

double HorizonProblem::cost(const Eigen::VectorXd& u) const {
  Eigen::VectorXd r(residual_count);
  residuals(u.data(), r.data());
  return 0.5 * r.squaredNorm();
}

}  // namespace anpc::peers
