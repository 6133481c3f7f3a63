#include "anpc/control/predictive_controller.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "anpc/control/nominal_predictor.hpp"
#include "anpc/plant/kinematics.hpp"
#include "small_cholesky.hpp"

namespace anpc::control {

std::string_view to_string(Optimizer o) {
  switch (o) {
    case Optimizer::Paper:
      return "paper";
    case Optimizer::Gradient:
      return "gradient";
    case Optimizer::GaussNewton:
      return "gauss-newton";
    case Optimizer::GaussNewtonReusedHessian:
      return "gauss-newton-reused-hessian";
    case Optimizer::RealTimeIteration:
      return "rti";
  }
  return "unknown";
}

std::optional<Optimizer> optimizer_from_string(std::string_view name) {
  for (const Optimizer o : {Optimizer::Paper, Optimizer::Gradient, Optimizer::GaussNewton,
                            Optimizer::GaussNewtonReusedHessian, Optimizer::RealTimeIteration}) {
    if (to_string(o) == name) return o;
  }
  return std::nullopt;
}

std::string_view to_string(ApplyRule a) { return a == ApplyRule::First ? "first" : "last"; }

std::optional<ApplyRule> apply_rule_from_string(std::string_view s) {
  if (s == "first") return ApplyRule::First;
  if (s == "last") return ApplyRule::Last;
  return std::nullopt;
}

namespace {
void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("predictive controller: " + what);
}
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Speed (v, omega) over one sample from its two poses (see the header) and its derivatives with
/// respect to the later pose (columns 0-2) and the earlier one (3-5).
struct SampleSpeed {
  Eigen::Vector2d value;
  Eigen::Matrix<double, 2, 6> d_pose;
};
SampleSpeed sample_speed(const Pose& from, const Pose& to, double ts) {
  const double dx = to.x() - from.x();
  const double dy = to.y() - from.y();
  const double mid = 0.5 * (from.z() + to.z());
  const double c = std::cos(mid) / ts;
  const double s = std::sin(mid) / ts;
  const double d_mid = 0.5 * (-dx * s + dy * c);  // dv / dtheta of either pose
  SampleSpeed out;
  out.value = {dx * c + dy * s, (to.z() - from.z()) / ts};
  out.d_pose << c, s, d_mid, -c, -s, d_mid,  //
      0, 0, 1.0 / ts, 0, 0, -1.0 / ts;
  return out;
}
}  // namespace

void PredictiveSettings::validate(double sample_time_s) const {
  require(horizon >= 1 && horizon <= 50, "horizon must be in [1, 50]");
  require(tail_steps >= 0 && tail_steps <= 50, "tail_steps must be in [0, 50]");
  require(std::isfinite(prediction_step_s) && prediction_step_s >= 0,
          "prediction_step_s must be finite and >= 0");
  if (prediction_step_s > 0) {
    const double ratio = prediction_step_s / sample_time_s;
    char what[160];
    std::snprintf(what, sizeof what,
                  "prediction_step_s (%g s) must be a whole multiple of sample_time_s (%g s), at "
                  "most 1000 of it",
                  prediction_step_s, sample_time_s);
    require(ratio >= 1 - 1e-9 && ratio <= 1000 && std::abs(ratio - std::round(ratio)) < 1e-6, what);
    require(std::round(ratio) == 1 || optimizer != Optimizer::RealTimeIteration,
            "the real-time iteration needs prediction_step_s equal to sample_time_s");
  }
  require(std::isfinite(q) && q >= 0, "q must be finite and >= 0");
  require(std::isfinite(q_theta) && q_theta >= 0, "q_theta must be finite and >= 0");
  require(std::isfinite(r) && r >= 0, "r must be finite and >= 0");
  require(std::isfinite(r_rate) && r_rate >= 0, "r_rate must be finite and >= 0");
  require(q + q_theta > 0, "q and q_theta cannot both be 0");
  require(std::isfinite(weight_step_s) && weight_step_s >= 0,
          "weight_step_s must be finite and >= 0");
  require(std::isfinite(q_v) && q_v >= 0, "q_v must be finite and >= 0");
  require(std::isfinite(q_omega) && q_omega >= 0, "q_omega must be finite and >= 0");
  require(std::isfinite(motion_limit_weight) && motion_limit_weight >= 0,
          "motion_limit_weight must be finite and >= 0");
  require(max_iterations >= 0 && max_iterations <= 10000, "max_iterations must be in [0, 10000]");
  require(tolerance >= 0 && tolerance <= 1, "tolerance must be in [0, 1]");
  require(std::isfinite(paper_learning_rate) && paper_learning_rate > 0,
          "paper_learning_rate must be positive");
  require(std::isfinite(time_budget_us) && time_budget_us >= 0, "time_budget_us must be >= 0");
}

PredictiveController::PredictiveController(const ControlContext& context,
                                           PredictiveSettings settings, Predictor& predictor,
                                           Feedforward& feedforward)
    : context_(context),
      settings_(settings),
      predictor_(predictor),
      feedforward_(feedforward),
      stride_([&] {
        context_.validate();
        settings_.validate(context_.sample_time_s);
        return settings_.stride(context_.sample_time_s);
      }()),
      step_s_(settings_.step_s(context_.sample_time_s)),

      sample_predictor_(stride_ > 1 && context_.estimator.kind != estimation::EstimatorKind::None
                            ? std::make_unique<NominalPredictor>(NominalPredictor::Settings{
                                  context_.nominal, context_.sample_time_s, 2})
                            : nullptr),
      estimator_(context_.estimator, sample_predictor_ ? *sample_predictor_ : predictor) {
  const int n = settings_.horizon;
  const int p = prediction_steps();
  nz_ = predictor_.state_size();
  require(nz_ >= 3, "the predictor's state must start with the pose");
  nu_ = 2 * n;
  // A row per term that can be nonzero: the speed errors with a weight, the limits that are set.
  const MotionLimits& m = context_.motion;
  // The paper's optimiser follows eqs. 55-58, which have no speed terms: it keeps the paper's
  // cost (limit_motion still holds the limits on what it applies).
  const bool paper = settings_.optimizer == Optimizer::Paper;
  const bool limit = settings_.motion_limit_weight > 0 && !paper;
  speed_row_[0] = settings_.q_v > 0 && !paper;
  speed_row_[1] = settings_.q_omega > 0 && !paper;
  limit_row_[0] = limit && (m.max_speed_mps < kInf || m.max_reverse_speed_mps < kInf);
  limit_row_[1] = limit && m.max_angular_speed_radps < kInf;
  extra_rows_ = speed_row_[0] + speed_row_[1] + limit_row_[0] + limit_row_[1];
  rows_per_sample_ = 3 + extra_rows_;
  nr_ = rows_per_sample_ * p + 2 * nu_;  // pose errors (and speeds, limits), effort, rate
  // The weights per step from those per weight_step_s (exactly 1 at Delta = weight_step_s).
  const double per_step = settings_.weight_step_s > 0 ? step_s_ / settings_.weight_step_s : 1.0;
  sq_q_ = std::sqrt(settings_.q * per_step);
  sq_q_v_ = std::sqrt(settings_.q_v * per_step);
  sq_q_omega_ = std::sqrt(settings_.q_omega * per_step);
  sq_limit_ = std::sqrt(settings_.motion_limit_weight * per_step);
  extra_d_pose_.assign(static_cast<std::size_t>(p), Eigen::Matrix<double, 4, 6>::Zero());
  reference_speed_.assign(static_cast<std::size_t>(p), Eigen::Vector2d::Zero());
  sq_q_theta_ = std::sqrt(settings_.q_theta * per_step);
  r_step_ = settings_.r * per_step;
  sq_r_ = std::sqrt(r_step_);
  sq_r_rate_ = std::sqrt(settings_.r_rate / per_step);

  z0_.setZero(nz_);
  present_.setZero(nz_);
  coarse_window_.assign(static_cast<std::size_t>(p) + 2, Pose::Zero());
  states_.setZero(nz_, p + 1);
  b_.assign(static_cast<std::size_t>(p), Eigen::MatrixXd::Zero(nz_, 2));
  sensitivity_.setZero(nz_, nu_);
  sensitivity_next_.setZero(nz_, nu_);
  z_next_.setZero(nz_);
  adjoint_.setZero(nz_);
  adjoint_next_.setZero(nz_);
  tau_ref_.assign(static_cast<std::size_t>(p), Torques::Zero());
  reference_.assign(static_cast<std::size_t>(p) + 1, Pose::Zero());
  u_.setZero(nu_);
  u_trial_.setZero(nu_);
  gradient_.setZero(nu_);
  delta_.setZero(nu_);
  lower_.setConstant(nu_, -kInf);
  upper_.setConstant(nu_, kInf);
  active_.assign(static_cast<std::size_t>(nu_), 0);
  residuals_.setZero(nr_);
  jacobian_.setZero(nr_, nu_);
  // The effort and rate rows of the residual Jacobian do not depend on u: written once here
  // (predict() writes only the pose rows), and so is their part of J^T J.
  const int effort = rows_per_sample_ * p;
  const int rate = effort + nu_;
  jacobian_.block(effort, 0, nu_, nu_).diagonal().setConstant(sq_r_);
  for (int i = 0; i < nu_; ++i) {
    jacobian_(rate + i, i) = sq_r_rate_;
    if (i >= 2) jacobian_(rate + i, i - 2) = -sq_r_rate_;
  }
  hessian_constant_ = jacobian_.bottomRows(2 * nu_).transpose() * jacobian_.bottomRows(2 * nu_);
  hessian_.setZero(nu_, nu_);
  prepared_window_.assign(static_cast<std::size_t>(p) + 2, Pose::Zero());
  if (settings_.optimizer == Optimizer::RealTimeIteration) plan_.setZero(nu_);
  // Whether the predictor has an adjoint (the reused J^T J needs one): asked once, at z = 0.
  Torques unused;
  reuse_hessian_ = settings_.optimizer == Optimizer::GaussNewtonReusedHessian &&
                   predictor_.step_adjoint(z0_, Torques::Zero(), adjoint_, adjoint_next_, unused);
}

void PredictiveController::reset(const Pose& initial_pose) {
  estimator_.reset(initial_pose);
  if (sample_predictor_) {
    predictor_.reset(initial_pose);
    predictor_.current_state(present_);
  }
  feedforward_.reset(initial_pose);
  u_.setZero();
  last_applied_.setZero();
  have_previous_ = false;
  pose_gap_ = false;
  missed_samples_ = 0;
  hold_adaptation_ = true;  // no step has driven the first sample: nothing in it to learn
  reached_reference_ = false;
  prepared_ = false;
  plan_.setZero();
  diagnostics_ = {};
}

void PredictiveController::project(Eigen::VectorXd& u) const {
  u = u.cwiseMax(lower_).cwiseMin(upper_);
}

bool PredictiveController::over_budget(std::chrono::steady_clock::time_point start) const {
  if (settings_.time_budget_us <= 0.0) return false;
  const auto elapsed = std::chrono::steady_clock::now() - start;
  return std::chrono::duration<double, std::micro>(elapsed).count() >= settings_.time_budget_us;
}

const Eigen::VectorXd& PredictiveController::present_state() const {
  return sample_predictor_ ? present_ : estimator_.state();
}

ControlInput PredictiveController::coarse(const ControlInput& input) const noexcept {
  if (stride_ == 1) return input;
  ControlInput out = input;
  out.reference = coarse_window_;
  return out;
}

void PredictiveController::shift_plan(bool hold) noexcept {
  const int n = settings_.horizon;
  if (stride_ == 1) {
    for (int i = 0; i + 1 < n; ++i) u_.segment<2>(2 * i) = u_.segment<2>(2 * i + 2);
    if (!hold) return;
    for (int i = 0; i + 1 < prediction_steps(); ++i) {
      tau_ref_[static_cast<std::size_t>(i)] = tau_ref_[static_cast<std::size_t>(i) + 1];
    }
    u_.segment<2>(2 * (n - 1)).setZero();
    return;
  }
  const double f = 1.0 / stride_;
  for (int i = 0; i + 1 < n; ++i) {
    u_.segment<2>(2 * i) += f * (u_.segment<2>(2 * i + 2) - u_.segment<2>(2 * i));
  }
  if (!hold) return;
  for (int i = 0; i + 1 < prediction_steps(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    tau_ref_[k] += f * (tau_ref_[k + 1] - tau_ref_[k]);
  }
}

void PredictiveController::set_up_horizon(const ControlInput& input, const Eigen::VectorXd& z0) {
  const int n = settings_.horizon;
  z0_ = z0;
  for (std::size_t i = 0; i < coarse_window_.size(); ++i) {
    coarse_window_[i] = input.reference[i * static_cast<std::size_t>(stride_)];
  }
  feedforward_.reference_torques(coarse(input), tau_ref_);
  for (int i = 0; i <= prediction_steps(); ++i) {
    reference_[static_cast<std::size_t>(i)] = coarse_window_[static_cast<std::size_t>(i)];
  }
  // The reference's speeds, which the speed rows of every prediction compare with.
  if (speed_row_[0] || speed_row_[1]) {
    for (int i = 0; i < prediction_steps(); ++i) {
      const auto k = static_cast<std::size_t>(i);
      reference_speed_[k] = sample_speed(reference_[k], reference_[k + 1], step_s_).value;
    }
  }
  last_applied_ = input.last_applied;
  // The last step's pose, unless a sample was missed since (then none: a speed over two samples
  // is not one over one).
  previous_pose_ = have_previous_ && !pose_gap_ ? present_pose_ : z0_.head<3>();
  present_pose_ = z0_.head<3>();
  pose_gap_ = false;
  // The 2 pi k that wraps the present orientation error into (-pi, pi]: the predicted errors
  // are measured from the same branch, so that the cost has no jump inside the optimiser.
  const double present_error = reference_[0].z() - z0_[2];
  theta_branch_ = present_error - wrap_angle(present_error);
  // Bounds on the corrections so that tau_ref + tau' stays within the limits.
  for (int i = 0; i < n; ++i) {
    const Torques& ref = tau_ref_[static_cast<std::size_t>(i)];
    lower_[2 * i] = -context_.limits.max_abs_right_Nm - ref.x();
    upper_[2 * i] = context_.limits.max_abs_right_Nm - ref.x();
    lower_[2 * i + 1] = -context_.limits.max_abs_left_Nm - ref.y();
    upper_[2 * i + 1] = context_.limits.max_abs_left_Nm - ref.y();
  }
  // Warm start: the last solution moved on by one sample.
  if (settings_.warm_start && have_previous_) {
    shift_plan(false);
  } else {
    u_.setZero();
  }
  if (!u_.allFinite()) u_.setZero();
  project(u_);
}

void PredictiveController::speed_rows(int i, const Pose& from, const Pose& to) {
  if (extra_rows_ == 0) return;
  const double ts = step_s_;
  const auto k = static_cast<std::size_t>(i);
  const SampleSpeed speed = sample_speed(from, to, ts);
  Eigen::Matrix<double, 4, 6>& d = extra_d_pose_[k];
  int row = rows_per_sample_ * i + 3;
  int e = 0;
  if (speed_row_[0] || speed_row_[1]) {
    const Eigen::Vector2d& reference = reference_speed_[k];
    const Eigen::Vector2d weight(sq_q_v_, sq_q_omega_);
    for (int j = 0; j < 2; ++j) {
      if (!speed_row_[j]) continue;
      residuals_[row + e] = weight[j] * (speed.value[j] - reference[j]);
      d.row(e) = weight[j] * speed.d_pose.row(j);
      ++e;
    }
  }
  if (limit_row_[0] || limit_row_[1]) {
    const MotionLimits& m = context_.motion;
    const Eigen::Vector2d high(m.max_speed_mps, m.max_angular_speed_radps);
    const Eigen::Vector2d low(-m.max_reverse_speed_mps, -m.max_angular_speed_radps);
    for (int j = 0; j < 2; ++j) {
      if (!limit_row_[j]) continue;
      const double value = speed.value[j];
      const double excess = value > high[j] ? value - high[j] : low[j] - value;
      if (excess > 0) {
        const double sign = value > high[j] ? 1.0 : -1.0;
        residuals_[row + e] = sq_limit_ * excess;
        d.row(e) = sq_limit_ * sign * speed.d_pose.row(j);
      } else {
        residuals_[row + e] = 0.0;
        d.row(e).setZero();
      }
      ++e;
    }
  }
}

double PredictiveController::predict(const Eigen::VectorXd& u, Derivatives derivatives) {
  const int n = settings_.horizon;
  const int steps = prediction_steps();
  const int rows = rows_per_sample_;
  const bool full = derivatives == Derivatives::Full;
  states_.col(0) = z0_;
  for (int i = 0; i < steps; ++i) {
    const auto k = static_cast<std::size_t>(i);
    // Past the horizon (the tail) the corrections are zero: the tail only judges the state the
    // horizon leaves the robot in.
    const Torques tau = i < n ? Torques(tau_ref_[k] + u.segment<2>(2 * i)) : tau_ref_[k];
    if (derivatives == Derivatives::None) {
      predictor_.step(states_.col(i), tau, z_next_, nullptr, nullptr);
    } else {
      // d z_{i+1} / d u = A_i d z_i / d u + B_i E_i, by the predictor's tangent step; z_i
      // depends on the first 2i corrections only.
      const int cols = full ? std::min(2 * i, nu_) : 0;
      predictor_.step_sensitivity(states_.col(i), tau, z_next_, sensitivity_.leftCols(cols),
                                  sensitivity_next_.leftCols(cols), i < n ? &b_[k] : nullptr);
      if (full) {
        if (i < n) sensitivity_next_.middleCols<2>(2 * i) = b_[k];
        sensitivity_.swap(sensitivity_next_);
        const int next_cols = std::min(2 * (i + 1), nu_);
        jacobian_.block(rows * i, 0, 2, next_cols) =
            -sq_q_ * sensitivity_.block(0, 0, 2, next_cols);
        jacobian_.block(rows * i + 2, 0, 1, next_cols) =
            -sq_q_theta_ * sensitivity_.block(2, 0, 1, next_cols);
      }
    }
    states_.col(i + 1) = z_next_;
    const Pose& ref = reference_[k + 1];
    residuals_[rows * i] = sq_q_ * (ref.x() - z_next_[0]);
    residuals_[rows * i + 1] = sq_q_ * (ref.y() - z_next_[1]);
    // The orientation error on the branch chosen once per step (see set_up_horizon): continuous in
    // u.
    residuals_[rows * i + 2] = sq_q_theta_ * (ref.z() - z_next_[2] - theta_branch_);
    if (extra_rows_ > 0) {
      speed_rows(i, states_.col(i).head<3>(), z_next_.head<3>());
      if (full) {
        // The speed rows of sample i see poses i + 1 (sensitivity_, now) and i (the one before,
        // in sensitivity_next_ after the swap, whose first 2i columns are set).
        const int next_cols = std::min(2 * (i + 1), nu_);
        const int cols = std::min(2 * i, nu_);
        const auto& d = extra_d_pose_[k];
        auto block = jacobian_.block(rows * i + 3, 0, extra_rows_, next_cols);
        block.noalias() =
            d.topLeftCorner(extra_rows_, 3) * sensitivity_.topRows<3>().leftCols(next_cols);
        block.leftCols(cols).noalias() +=
            d.block(0, 3, extra_rows_, 3) * sensitivity_next_.topRows<3>().leftCols(cols);
      }
    }
  }
  const int effort = rows * steps;
  const int rate = effort + nu_;
  residuals_.segment(effort, nu_) = sq_r_ * u;
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Torques tau = tau_ref_[k] + u.segment<2>(2 * i);
    const Torques previous =
        i == 0 ? last_applied_ : Torques(tau_ref_[k - 1] + u.segment<2>(2 * i - 2));
    residuals_.segment<2>(rate + 2 * i) = sq_r_rate_ * (tau - previous);
  }
  return 0.5 * residuals_.squaredNorm();
}

void PredictiveController::horizon_gradient(Eigen::VectorXd& gradient) const {
  gradient.noalias() = jacobian_.transpose() * residuals_;
}

// Backward over the prediction: lambda_n = dJ/dz_n = (pose residual term of n) +
// (dF/dz at z_n)^T lambda_{n+1}, and dJ/dtau_n = (dF/dtau at z_n)^T lambda_{n+1}; the effort and
// rate rows are constant, their part is J_c^T r_c.
bool PredictiveController::adjoint_gradient(const Eigen::VectorXd& u, Eigen::VectorXd& gradient) {
  const int n = settings_.horizon;
  const int steps = prediction_steps();
  gradient.noalias() = jacobian_.bottomRows(2 * nu_).transpose() * residuals_.tail(2 * nu_);
  adjoint_.setZero();
  for (int i = steps - 1; i >= 0; --i) {
    const auto k = static_cast<std::size_t>(i);
    // z_{i+1}'s own residuals: r = sqrt(q) (reference - pose).
    const int row = rows_per_sample_ * i;
    adjoint_[0] -= sq_q_ * residuals_[row];
    adjoint_[1] -= sq_q_ * residuals_[row + 1];
    adjoint_[2] -= sq_q_theta_ * residuals_[row + 2];
    // The speed rows of sample i (z_{i+1} its later pose) and of sample i + 1 (its earlier).
    if (extra_rows_ > 0) {
      const auto e = static_cast<Eigen::Index>(extra_rows_);
      adjoint_.head<3>().noalias() +=
          extra_d_pose_[k].topLeftCorner(e, 3).transpose() * residuals_.segment(row + 3, e);
      if (i + 1 < steps) {
        adjoint_.head<3>().noalias() += extra_d_pose_[k + 1].block(0, 3, e, 3).transpose() *
                                        residuals_.segment(row + rows_per_sample_ + 3, e);
      }
    }
    const Torques tau = i < n ? Torques(tau_ref_[k] + u.segment<2>(2 * i)) : tau_ref_[k];
    Torques d_tau;
    if (!predictor_.step_adjoint(states_.col(i), tau, adjoint_, adjoint_next_, d_tau)) {
      return false;
    }
    if (i < n) gradient.segment<2>(2 * i) += d_tau;
    adjoint_.swap(adjoint_next_);
  }
  return true;
}

void PredictiveController::paper_gradient(const Eigen::VectorXd& u,
                                          Eigen::VectorXd& gradient) const {
  const int n = settings_.horizon;
  for (int i = 0; i < n; ++i) {
    // e(t+i+1) weighted: Q e = sqrt(Q) * residual.
    const int row = rows_per_sample_ * i;
    const Eigen::Vector3d weighted_error(sq_q_ * residuals_[row], sq_q_ * residuals_[row + 1],
                                         sq_q_theta_ * residuals_[row + 2]);
    const Eigen::Matrix<double, 3, 2> jac = b_[static_cast<std::size_t>(i)].topRows<3>();
    gradient.segment<2>(2 * i) = -jac.transpose() * weighted_error + r_step_ * u.segment<2>(2 * i);
  }
}

void PredictiveController::factor_hessian() {
  // J^T J: the pose rows (with the speed and limit rows of each sample) change with u, the
  // effort and rate rows do not. Column a of the pose rows is zero above sample a / 2's rows
  // (u_a acts from pose a / 2 + 1 on, so on sample a / 2's speed): the lower triangle
  // over the nonzero rows only. Then the damping, and the Cholesky factor in its place.
  const int pose_rows = rows_per_sample_ * prediction_steps();
  for (int a = 0; a < nu_; ++a) {
    const int first = rows_per_sample_ * (a / 2);
    const auto column = jacobian_.col(a).segment(first, pose_rows - first);
    for (int b = a; b < nu_; ++b) {
      const int from = rows_per_sample_ * (b / 2);
      hessian_(b, a) =
          column.tail(pose_rows - from).dot(jacobian_.col(b).segment(from, pose_rows - from)) +
          hessian_constant_(b, a);
    }
    hessian_(a, a) += damping_ * (1.0 + hessian_(a, a));
  }
  // The active set: a correction at its bound whose descent direction points beyond it is held
  // there; its row and column of the system become the identity's, so the solve gives it no
  // step and the others the Newton step of the reduced problem.
  any_held_ = false;
  for (int a = 0; a < nu_; ++a) {
    const bool held =
        (u_[a] <= lower_[a] && gradient_[a] > 0.0) || (u_[a] >= upper_[a] && gradient_[a] < 0.0);
    active_[static_cast<std::size_t>(a)] = held;
    if (!held) continue;
    any_held_ = true;
    hessian_.row(a).head(a).setZero();
    hessian_.col(a).tail(nu_ - a).setZero();
    hessian_(a, a) = 1.0;
  }
  hessian_factored_ = detail::cholesky_in_place(hessian_);
}

// What the Gauss-Newton iterations carry from one to the next: where the workspace's prediction,
// derivatives and J^T J were taken, and the iteration's trial.
struct PredictiveController::GaussNewtonIterate {
  double cost = 0.0;             // J1 at u_
  bool derivatives_at_u = true;  // jacobian_ and gradient_ are u_'s
  bool prediction_at_u = true;   // states_ and residuals_ are u_'s
  bool hessian_at_u = false;     // hessian_ holds the factor of J^T J at u_
  bool have_hessian = false;     // ... at u_ or at an earlier point of this step
  double last_decrease = kInf;   // what the last accepted iteration lowered J1 by
  bool last = false;             // this iteration is the last (see gauss_newton_solve)
  bool first_trial = false;      // the line search accepted the full step
  double trial_cost = 0.0;       // J1 at u_trial_
  bool at_bounds = false;        // the last step held a correction or the bounds cut it
};

// Levenberg-Marquardt on the residuals. With reuse_hessian_ the first iteration's J^T J (and its
// factor) serves the later ones, whose gradient comes from the adjoint at the prediction each
// trial already made: an iteration costs a prediction and a backward pass instead of a
// prediction with 2N forward directions. When such a step fails, J is formed anew at u.
int PredictiveController::optimise_gauss_newton(std::chrono::steady_clock::time_point start) {
  GaussNewtonIterate it;
  it.cost = predict(u_, Derivatives::Full);
  diagnostics_.initial_cost = it.cost;
  horizon_gradient(gradient_);
  int iterations = 0;
  for (; iterations < settings_.max_iterations; ++iterations) {
    if (over_budget(start)) {
      diagnostics_.stopped_on_budget = true;
      break;
    }
    gauss_newton_linearise(it);
    gauss_newton_solve(it, iterations);
    if (!gauss_newton_line_search(it)) {
      if (it.hessian_at_u) {
        // Against bounds the projected step may climb where a shorter, more gradient-like one
        // descends: more damping, and again from u_ (a new active set with it).
        const bool retry = it.at_bounds && damping_ < 1e6;
        damping_ = std::min(damping_ * 10.0, 1e6);
        if (!retry) break;
        it.have_hessian = false;
        continue;
      }
      it.have_hessian = false;  // a J^T J from an earlier point no longer fits: form it at u_
      continue;
    }
    if (gauss_newton_accept(it)) {
      ++iterations;
      break;
    }
  }
  // The prediction left in the workspace is that of the returned corrections.
  if (!it.prediction_at_u) it.cost = predict(u_, Derivatives::None);
  diagnostics_.final_cost = it.cost;
  return iterations;
}

void PredictiveController::gauss_newton_linearise(GaussNewtonIterate& it) {
  if (it.have_hessian && reuse_hessian_) return;
  if (!it.derivatives_at_u) {
    it.cost = predict(u_, Derivatives::Full);
    horizon_gradient(gradient_);
    it.prediction_at_u = it.derivatives_at_u = true;
  }
  factor_hessian();
  it.hessian_at_u = it.have_hessian = true;
}

void PredictiveController::linearise() {
  (void)predict(u_, Derivatives::Full);
  horizon_gradient(gradient_);  // the active set of the torque bounds needs it
  factor_hessian();
}

void PredictiveController::hold_active(Eigen::VectorXd& rhs) const noexcept {
  for (int a = 0; a < nu_; ++a) {
    if (active_[static_cast<std::size_t>(a)]) rhs[a] = 0.0;
  }
}

void PredictiveController::gauss_newton_solve(GaussNewtonIterate& it, int iteration) {
  delta_ = -gradient_;
  hold_active(delta_);
  if (hessian_factored_) {
    detail::cholesky_solve_in_place(hessian_, delta_);
  } else {
    // The damped J^T J is positive definite whenever it is finite (the damping is > 0): the
    // factor fails only on non-finite derivatives. No step then; the step ends with the
    // corrections it had and more damping for the next.
    delta_.setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  // The last iteration needs no derivatives at its trial: the one the bound allows, or one
  // whose full step the Gauss-Newton model, J ~ J(u) + g^T d + 1/2 d^T H d, says lowers J by
  // less than the tolerance (1/2 g^T H^-1 g, with the damped H).
  it.last = iteration + 1 == settings_.max_iterations ||
            -0.5 * gradient_.dot(delta_) < settings_.tolerance * it.cost;
}

bool PredictiveController::gauss_newton_line_search(GaussNewtonIterate& it) {
  // With a J^T J from an earlier point, a failed full step means it no longer fits: no line
  // search on it, a new one instead.
  const int searches = it.hessian_at_u ? 12 : 1;
  if (!delta_.allFinite()) return false;
  double alpha = 1.0;
  for (int search = 0; search < searches; ++search, alpha *= 0.5) {
    u_trial_ = u_ + alpha * delta_;
    if (search == 0) {
      it.at_bounds = any_held_ || (u_trial_.array() < lower_.array()).any() ||
                     (u_trial_.array() > upper_.array()).any();
    }
    project(u_trial_);
    // Without reuse the full step is nearly always taken: predict it with the derivatives the
    // next iteration needs, instead of predicting it again once accepted.
    const bool full = search == 0 && !reuse_hessian_ && !it.last;
    it.trial_cost = predict(u_trial_, full ? Derivatives::Full : Derivatives::None);
    it.prediction_at_u = it.derivatives_at_u = false;
    if (std::isfinite(it.trial_cost) && it.trial_cost < it.cost) {
      it.first_trial = search == 0;
      return true;
    }
  }
  return false;
}

bool PredictiveController::gauss_newton_accept(GaussNewtonIterate& it) {
  damping_ = std::max(damping_ * 0.3, 1e-9);
  const double decrease = (it.cost - it.trial_cost) / std::max(it.cost, 1e-300);
  // A J^T J from an earlier point is kept while it converges fast: while each iteration
  // lowers J by at most a tenth of what the one before did. Slower, and the next forms it anew.
  if (!it.hessian_at_u && it.cost - it.trial_cost > 0.1 * it.last_decrease) {
    it.have_hessian = false;
  }
  it.last_decrease = it.cost - it.trial_cost;
  u_ = u_trial_;
  it.cost = it.trial_cost;
  it.prediction_at_u = true;
  it.derivatives_at_u = !reuse_hessian_ && it.first_trial && !it.last;
  it.hessian_at_u = false;
  ++diagnostics_.accepted_iterations;
  if (it.last || decrease < settings_.tolerance) return true;
  if (it.derivatives_at_u) {
    horizon_gradient(gradient_);
  } else if (reuse_hessian_) {
    (void)adjoint_gradient(u_, gradient_);  // the predictor has one (see the constructor)
  }
  return false;
}

int PredictiveController::optimise_gradient(std::chrono::steady_clock::time_point start) {
  double cost = predict(u_, Derivatives::Full);
  diagnostics_.initial_cost = cost;
  horizon_gradient(gradient_);
  // A first step from the curvature scale |J|_F^2 / (2N), then backtracking and growth.
  const double curvature = jacobian_.squaredNorm() / nu_;
  step_size_ = curvature > 0 ? 1.0 / curvature : 1.0;
  int iterations = 0;
  for (; iterations < settings_.max_iterations; ++iterations) {
    if (over_budget(start)) {
      diagnostics_.stopped_on_budget = true;
      break;
    }
    bool accepted = false;
    double trial_cost = cost;
    double alpha = step_size_;
    for (int search = 0; search < 20; ++search, alpha *= 0.5) {
      u_trial_ = u_ - alpha * gradient_;
      project(u_trial_);
      trial_cost = predict(u_trial_, Derivatives::None);
      // Armijo on the projected step.
      if (std::isfinite(trial_cost) && trial_cost <= cost - 1e-4 * gradient_.dot(u_ - u_trial_) &&
          trial_cost < cost) {
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
    step_size_ = 2.0 * alpha;
    const double decrease = (cost - trial_cost) / std::max(cost, 1e-300);
    u_ = u_trial_;
    cost = predict(u_, Derivatives::Full);
    horizon_gradient(gradient_);
    ++diagnostics_.accepted_iterations;
    if (decrease < settings_.tolerance) {
      ++iterations;
      break;
    }
  }
  diagnostics_.final_cost = cost;
  return iterations;
}

int PredictiveController::optimise_paper(std::chrono::steady_clock::time_point start) {
  double cost = predict(u_, Derivatives::OneStep);
  diagnostics_.initial_cost = cost;
  int iterations = 0;
  // Eqs. 53-58 as written: a fixed step along the one-step-Jacobian gradient, no line search.
  for (; iterations < settings_.max_iterations; ++iterations) {
    if (over_budget(start)) {
      diagnostics_.stopped_on_budget = true;
      break;
    }
    paper_gradient(u_, gradient_);
    u_trial_ = u_ - settings_.paper_learning_rate * gradient_;
    project(u_trial_);
    // Eqs. 55-58 need only the one-step Jacobians B_n.
    const double trial_cost = predict(u_trial_, Derivatives::OneStep);
    if (!std::isfinite(trial_cost) || !u_trial_.allFinite()) break;
    if (trial_cost > cost) diagnostics_.monotone = false;
    u_ = u_trial_;
    cost = trial_cost;
    ++diagnostics_.accepted_iterations;
  }
  diagnostics_.final_cost = cost;
  return iterations;
}

void PredictiveController::hold_last_plan(ControlOutput& output, bool shift) noexcept {
  const int steps = prediction_steps();
  ++missed_samples_;
  if (!have_previous_ || missed_samples_ >= steps * stride_ ||
      settings_.apply != ApplyRule::First) {
    return;
  }
  // Shift the plan by one sample: element 0 is now the sample that starts (prepare() has shifted
  // it and set tau_ref for this sample's window already).
  if (shift) shift_plan(true);
  const Torques tau_ref = tau_ref_[0];
  const Torques tau_feedback = u_.segment<2>(0);
  const Torques tau = context_.limits.clamp(tau_ref + tau_feedback);
  if (!tau.allFinite()) return;
  output.tau_ref = tau_ref;
  output.tau_feedback = tau_feedback;
  output.tau = tau;
  limit_motion(output);
}

Eigen::Vector2d PredictiveController::present_velocity() const {
  // The mean velocity over the sample that ended, moved to its end by half the acceleration the
  // applied torques give on the catalogue robot (the torques are held, eqs. 8-9).
  // Without it in the predictor's state, from the last two estimated poses (the same pose twice,
  // so zero, on the first step and after a missed sample).
  Eigen::Vector2d mean;
  if (!predictor_.mean_velocity(z0_, last_applied_, mean, nullptr)) {
    mean = sample_speed(previous_pose_, z0_.head<3>(), context_.sample_time_s).value;
    return mean + 0.5 * context_.sample_time_s *
                      plant::accelerations_for_torques(context_.nominal, last_applied_);
  }
  // The predictor's mean is over its own step.
  return mean + 0.5 * step_s_ * plant::accelerations_for_torques(context_.nominal, last_applied_);
}

void PredictiveController::limit_motion(ControlOutput& output) const noexcept {
  if (!context_.motion.active()) return;
  const Torques limited =
      control::limit_motion(context_.motion, context_.nominal, context_.sample_time_s,
                            present_velocity(), output.tau, context_.limits);
  if (limited != output.tau) {
    output.motion_limited = true;
    output.tau_feedback = limited - output.tau_ref;  // not a sum: tau may be huge
    output.tau = limited;
  }
}

namespace {
/// The window reaches t + (N + tail + 1) Delta (`horizon` samples past the present) and every
/// pose in it is finite.
bool window_usable(const ControlInput& input, int horizon) {
  return input.reference.size() >= static_cast<std::size_t>(horizon) + 1 &&
         std::all_of(input.reference.begin(), input.reference.end(),
                     [](const Pose& p) { return p.allFinite(); });
}
}  // namespace

bool PredictiveController::estimate_present_state(const ControlInput& input, ControlOutput& output,
                                                  bool shift_plan) noexcept {
  const bool reference_ok = window_usable(input, horizon());
  // The estimate of the present state. Without a filter, a lost pose leaves none: the predictor
  // coasts on its model so that the next measurement meets the right sample.
  predictor_.hold_adaptation(hold_adaptation_);
  const Status estimate = estimator_.update(input.measurement(), input.last_applied);
  if (sample_predictor_) {
    // The predictor at its step learns the filtered pose at every sample (its phases).
    predictor_.observe(estimator_.pose(), input.last_applied);
    predictor_.current_state(present_);
  }
  const bool filtered = context_.estimator.kind != estimation::EstimatorKind::None;
  const bool estimate_ok = filtered
                               ? estimate != Status::NonFinite && estimator_.state().allFinite()
                               : input.measured_pose.allFinite();
  if (!reference_ok || !estimate_ok || !input.last_applied.allFinite() ||
      !std::isfinite(input.t_s)) {
    // No optimisation on garbage: the last plan's next sample is applied open loop, for as many
    // samples as the plan reaches; then zero torque. The speed limits see the present estimate.
    if (present_state().allFinite()) z0_ = present_state();
    if (input.last_applied.allFinite()) last_applied_ = input.last_applied;
    pose_gap_ = true;
    hold_last_plan(output, shift_plan);
    output.estimated_pose = estimator_.pose();
    output.status = Status::InvalidInput;
    return false;
  }
  missed_samples_ = 0;
  return true;
}

Status PredictiveController::step(const ControlInput& input, ControlOutput& output) noexcept {
  if (settings_.optimizer == Optimizer::RealTimeIteration) return feedback(input, output);
  const auto start = std::chrono::steady_clock::now();
  diagnostics_ = {};
  output = ControlOutput{};
  if (!estimate_present_state(input, output, true)) return output.status;

  // The feedforward and its adaptation see the estimated pose.
  const bool filtered = context_.estimator.kind != estimation::EstimatorKind::None;
  ControlInput estimated = input;
  estimated.measured_pose = estimator_.pose();
  set_up_horizon(filtered ? estimated : input, present_state());
  int iterations = 0;
  switch (settings_.optimizer) {
    case Optimizer::GaussNewton:
    case Optimizer::GaussNewtonReusedHessian:
      iterations = optimise_gauss_newton(start);
      break;
    case Optimizer::Gradient:
      iterations = optimise_gradient(start);
      break;
    case Optimizer::Paper:
      iterations = optimise_paper(start);
      break;
    case Optimizer::RealTimeIteration:
      break;  // feedback(), above
  }
  have_previous_ = true;
  return finish_step(filtered ? estimated : input, iterations, output);
}

Status PredictiveController::finish_step(const ControlInput& seen, int iterations,
                                         ControlOutput& output) noexcept {
  const int n = settings_.horizon;
  Status status = Status::Ok;
  if (!u_.allFinite() || !std::isfinite(diagnostics_.final_cost)) {
    u_.setZero();
    status = Status::NonFinite;
  } else if (diagnostics_.stopped_on_budget) {
    status = Status::TimeBudget;
  } else if (iterations >= settings_.max_iterations && settings_.max_iterations > 0 &&
             settings_.optimizer != Optimizer::Paper &&
             settings_.optimizer != Optimizer::RealTimeIteration) {
    status = Status::MaxIterations;
  }
  const int applied = settings_.apply == ApplyRule::First ? 0 : n - 1;
  output.tau_ref = tau_ref_[0].allFinite() ? tau_ref_[0] : Torques::Zero();
  output.tau_feedback = u_.segment<2>(2 * applied);
  if (stride_ > 1 && prediction_steps() > 1 && tau_ref_[1].allFinite()) {
    // The feedforward's step torques are a smooth torque's means over each step, which belong
    // to the steps' middles; the sample that starts is the first 1/m of step 0. Its feedforward
    // is the line through the first two means at the sample's middle, tau_ref(0) - (tau_ref(1)
    // - tau_ref(0)) (1 - 1/m) / 2: held, it would reach the robot (Delta - Ts) / 2 late. Only
    // the feedforward, which no measurement feeds back into (the plan's corrections moved so
    // make a loop with the rate weight that grows: docs/control.md).
    output.tau_ref -= (0.5 * (1.0 - 1.0 / stride_)) * (tau_ref_[1] - output.tau_ref);
  }
  output.tau = context_.limits.clamp(output.tau_ref + output.tau_feedback);
  limit_motion(output);
  if (!output.tau.allFinite()) {
    output.tau.setZero();
    status = Status::NonFinite;
  }
  output.iterations = iterations;
  output.estimated_pose = estimator_.pose();
  output.cost = diagnostics_.final_cost;
  output.status = status;
  const auto at_limit = [](double tau, double limit) {
    return std::isfinite(limit) && std::abs(tau) >= limit * (1.0 - 1e-9);
  };
  // The start's transient lasts until the robot first comes within adapt_hold_error_m of the
  // reference; a large error later is the plant's change, which the model has to learn.
  if ((seen.reference[0].head<2>() - output.estimated_pose.head<2>()).norm() <=
      settings_.adapt_hold_error_m) {
    reached_reference_ = true;
  }
  hold_adaptation_ =
      (settings_.adapt_hold_at_limits &&
       (output.motion_limited || at_limit(output.tau.x(), context_.limits.max_abs_right_Nm) ||
        at_limit(output.tau.y(), context_.limits.max_abs_left_Nm))) ||
      !reached_reference_;
  feedforward_.adapt(coarse(seen), output.tau);
  return status;
}

// Real-time iteration (docs/control.md): the preparation phase does everything that does not need
// the measurement at the state predicted for it, so that the feedback phase after the measurement
// costs a prediction without derivatives, J^T r and two triangular solves.
Status PredictiveController::prepare(const ControlInput& next) noexcept {
  prepared_ = false;
  if (settings_.optimizer != Optimizer::RealTimeIteration) return Status::Ok;
  const Eigen::VectorXd& present = estimator_.state();
  if (!window_usable(next, horizon()) || !next.last_applied.allFinite() ||
      !std::isfinite(next.t_s) || !present.allFinite()) {
    return Status::InvalidInput;
  }
  if (have_previous_) {
    // The state the measurement will be compared with: the present estimate one sample on under
    // the torques applied over it. The feedforward sees its pose as the measured one.
    predictor_.step(present, next.last_applied, z_next_, nullptr, nullptr);
    ControlInput predicted = next;
    predicted.measured_pose = z_next_.head<3>();
    u_ = plan_;  // a second prepare() for another window shifts the same plan
    set_up_horizon(predicted, z_next_);
    linearise();
  } else {
    last_applied_ = next.last_applied;  // the first sample is solved in feedback (see there)
  }
  const std::size_t poses = prepared_window_.size();
  std::copy_n(next.reference.begin(), poses, prepared_window_.begin());
  prepared_t_s_ = next.t_s;
  prepared_ = true;
  return Status::Ok;
}

bool PredictiveController::prepared_for(const ControlInput& input) const noexcept {
  return prepared_ && input.t_s == prepared_t_s_ && input.last_applied == last_applied_ &&
         input.reference.size() >= prepared_window_.size() &&
         std::equal(prepared_window_.begin(), prepared_window_.end(), input.reference.begin());
}

Status PredictiveController::feedback(const ControlInput& input, ControlOutput& output) noexcept {
  if (settings_.optimizer != Optimizer::RealTimeIteration) return step(input, output);
  if (!prepared_for(input)) (void)prepare(input);
  const bool prepared = prepared_;
  prepared_ = false;
  diagnostics_ = {};
  output = ControlOutput{};
  if (!estimate_present_state(input, output, !prepared)) {
    plan_ = u_;
    return output.status;
  }
  const bool filtered = context_.estimator.kind != estimation::EstimatorKind::None;
  ControlInput estimated = input;
  estimated.measured_pose = estimator_.pose();
  const ControlInput& seen = filtered ? estimated : input;
  if (!prepared && have_previous_) {
    // No prepared linearisation (the estimate before this measurement was unusable): linearise
    // at the estimate itself.
    set_up_horizon(seen, estimator_.state());
    linearise();
  }
  z0_ = estimator_.state();
  present_pose_ = z0_.head<3>();
  int iterations = 1;
  if (!have_previous_) {
    // The first sample after a reset has no plan to continue: it is solved to convergence, as
    // GaussNewton would (one step from zero corrections loses the robot in the lemniscate's
    // start, docs/control.md).
    set_up_horizon(seen, estimator_.state());
    iterations = optimise_gauss_newton(std::chrono::steady_clock::now());
  } else {
    iterations = real_time_iteration();
  }
  have_previous_ = true;
  const Status status = finish_step(seen, iterations, output);
  plan_ = u_;
  return status;
}

int PredictiveController::real_time_iteration() {
  // The residuals from the estimate, the gradient through the prepared Jacobian.
  const double cost = predict(u_, Derivatives::None);
  diagnostics_.initial_cost = diagnostics_.final_cost = cost;
  horizon_gradient(gradient_);
  if (!hessian_factored_) return 0;  // non-finite derivatives: no step (as gauss_newton_solve)
  delta_ = -gradient_;
  hold_active(delta_);
  detail::cholesky_solve_in_place(hessian_, delta_);
  u_trial_ = u_ + delta_;
  project(u_trial_);
  delta_ = u_trial_ - u_;
  u_ = u_trial_;
  // No prediction at the new corrections: the cost reported is the Gauss-Newton model's,
  // 1/2 |r + J delta|^2 (the workspace's residuals become the model's).
  residuals_.noalias() += jacobian_ * delta_;
  diagnostics_.final_cost = 0.5 * residuals_.squaredNorm();
  diagnostics_.accepted_iterations = 1;
  diagnostics_.monotone = diagnostics_.final_cost <= cost;
  return 1;
}

}  // namespace anpc::control
