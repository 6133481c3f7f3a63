// The horizon problem (horizon_problem.hpp): its set-up for a sample, the prediction of J1 with
// the residual Jacobian, and the gradients (exact, by the adjoint, the paper's).
#include "anpc/control/horizon_problem.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "predictive_internal.hpp"

namespace anpc::control {

struct HorizonProblem::Workspace {
  Workspace(const ControlContext& c, Predictor& p) : context(c), predictor(p) {}
  ControlContext context;
  Predictor& predictor;
  int n = 0;                        // N
  int steps = 0;                    // N + tail
  int nz = 0;                       // predictor state size
  int nu = 0;                       // 2N
  int nr = 0;                       // residual count
  int rows_per_sample = 0;          // pose (3), then the speed and limit rows that are on
  int extra_rows = 0;               // rows_per_sample - 3
  std::array<bool, 2> speed_row{};  // (v, omega): a row for the speed error
  std::array<bool, 2> limit_row{};  // (v, omega): a row for the excess over the limits
  double step_s = 0.0;              // Delta
  double sq_q = 0, sq_q_theta = 0, sq_r = 0, sq_r_rate = 0, sq_q_v = 0, sq_q_omega = 0;
  double sq_limit = 0;
  double r_step = 0;                // r per prediction step
  double speed_weight_scale = 1.0;  // set_speed_weight_scale's factor on q_v and q_omega
  double speed_scale = 1.0;         // its square root, on their rows

  Eigen::VectorXd z0;
  Eigen::MatrixXd states;            // nz x (N + tail + 1)
  std::vector<Eigen::MatrixXd> b;    // nz x 2 per step, dz_{n+1}/dtau_n
  Eigen::MatrixXd sensitivity;       // nz x 2N, d z_n / d u
  Eigen::MatrixXd sensitivity_next;  // nz x 2N
  Eigen::VectorXd z_next;
  Eigen::VectorXd adjoint, adjoint_next;         // nz, dJ/dz_n in the backward pass
  std::vector<Torques> tau_ref;                  // N + tail
  std::vector<Pose> reference;                   // N + tail + 1
  std::vector<Eigen::Vector2d> reference_speed;  // (v_r, omega_r) of each predicted sample
  /// The speed and limit rows of each sample as functions of its two poses: their derivatives
  /// with respect to the later pose (first 3 columns) and the earlier one (last 3).
  std::vector<Eigen::Matrix<double, 4, 6>> extra_d_pose;
  double theta_branch = 0.0;
  Torques last_applied = Torques::Zero();
  Eigen::VectorXd lower, upper;
  Eigen::VectorXd residuals;         // nr
  Eigen::MatrixXd jacobian;          // nr x 2N
  Eigen::MatrixXd hessian_constant;  // 2N x 2N, J^T J of the effort and rate rows

  /// Fills the speed and limit residuals of sample i (poses `from` and `to`) and their pose
  /// derivatives.
  void speed_rows(int i, const Pose& from, const Pose& to);
};

HorizonProblem::HorizonProblem(const ControlContext& context, const PredictiveSettings& settings,
                               Predictor& predictor)
    : w_(std::make_unique<Workspace>(context, predictor)) {
  context.validate();
  settings.validate(context.sample_time_s);
  Workspace& w = *w_;
  w.n = settings.horizon;
  w.steps = settings.horizon + settings.tail_steps;
  w.step_s = settings.step_s(context.sample_time_s);
  const int n = w.n;
  const int p = w.steps;
  w.nz = predictor.state_size();
  predictive_detail::require(w.nz >= 3, "the predictor's state must start with the pose");
  w.nu = 2 * n;
  // A row per term that can be nonzero: the speed errors with a weight, the limits that are set.
  const MotionLimits& m = context.motion;
  // The paper's optimiser follows eqs. 55-58, which have no speed terms: it keeps the paper's
  // cost (limit_motion still holds the limits on what it applies).
  const bool paper = settings.optimizer == Optimizer::Paper;
  const bool limit = settings.motion_limit_weight > 0 && !paper;
  w.speed_row[0] = settings.q_v > 0 && !paper;
  w.speed_row[1] = settings.q_omega > 0 && !paper;
  w.limit_row[0] = limit && (m.max_speed_mps < predictive_detail::kInf ||
                             m.max_reverse_speed_mps < predictive_detail::kInf);
  w.limit_row[1] = limit && m.max_angular_speed_radps < predictive_detail::kInf;
  w.extra_rows = w.speed_row[0] + w.speed_row[1] + w.limit_row[0] + w.limit_row[1];
  w.rows_per_sample = 3 + w.extra_rows;
  w.nr = w.rows_per_sample * p + 2 * w.nu;  // pose errors (and speeds, limits), effort, rate
  // The weights per step from those per weight_step_s (exactly 1 at Delta = weight_step_s).
  const double per_step = settings.weight_step_s > 0 ? w.step_s / settings.weight_step_s : 1.0;
  w.sq_q = std::sqrt(settings.q * per_step);
  w.sq_q_v = std::sqrt(settings.q_v * per_step);
  w.sq_q_omega = std::sqrt(settings.q_omega * per_step);
  w.sq_limit = std::sqrt(settings.motion_limit_weight * per_step);
  w.extra_d_pose.assign(static_cast<std::size_t>(p), Eigen::Matrix<double, 4, 6>::Zero());
  w.reference_speed.assign(static_cast<std::size_t>(p), Eigen::Vector2d::Zero());
  w.sq_q_theta = std::sqrt(settings.q_theta * per_step);
  w.r_step = settings.r * per_step;
  w.sq_r = std::sqrt(w.r_step);
  w.sq_r_rate = std::sqrt(settings.r_rate / per_step);

  w.z0.setZero(w.nz);
  w.states.setZero(w.nz, p + 1);
  w.b.assign(static_cast<std::size_t>(p), Eigen::MatrixXd::Zero(w.nz, 2));
  w.sensitivity.setZero(w.nz, w.nu);
  w.sensitivity_next.setZero(w.nz, w.nu);
  w.z_next.setZero(w.nz);
  w.adjoint.setZero(w.nz);
  w.adjoint_next.setZero(w.nz);
  w.tau_ref.assign(static_cast<std::size_t>(p), Torques::Zero());
  w.reference.assign(static_cast<std::size_t>(p) + 1, Pose::Zero());
  w.lower.setConstant(w.nu, -predictive_detail::kInf);
  w.upper.setConstant(w.nu, predictive_detail::kInf);
  w.residuals.setZero(w.nr);
  w.jacobian.setZero(w.nr, w.nu);
  // The effort and rate rows of the residual Jacobian do not depend on u: written once here
  // (evaluate() writes only the pose rows), and so is their part of J^T J.
  const int effort = w.rows_per_sample * p;
  const int rate = effort + w.nu;
  w.jacobian.block(effort, 0, w.nu, w.nu).diagonal().setConstant(w.sq_r);
  for (int i = 0; i < w.nu; ++i) {
    w.jacobian(rate + i, i) = w.sq_r_rate;
    if (i >= 2) w.jacobian(rate + i, i - 2) = -w.sq_r_rate;
  }
  w.hessian_constant =
      w.jacobian.bottomRows(2 * w.nu).transpose() * w.jacobian.bottomRows(2 * w.nu);
}

HorizonProblem::~HorizonProblem() = default;
HorizonProblem::HorizonProblem(HorizonProblem&&) noexcept = default;

void HorizonProblem::set_up(const ControlInput& input, const Eigen::VectorXd& present,
                            Feedforward& feedforward) noexcept {
  Workspace& w = *w_;
  const int n = w.n;
  w.z0 = present;
  feedforward.reference_torques(input, w.tau_ref);
  for (int i = 0; i <= w.steps; ++i) {
    w.reference[static_cast<std::size_t>(i)] = input.reference[static_cast<std::size_t>(i)];
  }
  // The reference's speeds, which the speed rows of every prediction compare with.
  if (w.speed_row[0] || w.speed_row[1]) {
    for (int i = 0; i < w.steps; ++i) {
      const auto k = static_cast<std::size_t>(i);
      w.reference_speed[k] =
          predictive_detail::sample_speed(w.reference[k], w.reference[k + 1], w.step_s).value;
    }
  }
  w.last_applied = input.last_applied;
  // The 2 pi k that wraps the present orientation error into (-pi, pi]: the predicted errors
  // are measured from the same branch, so that the cost has no jump inside the optimiser.
  const double present_error = w.reference[0].z() - w.z0[2];
  w.theta_branch = present_error - wrap_angle(present_error);
  // Bounds on the corrections so that tau_ref + tau' stays within the limits.
  const plant::TorqueLimits& limits = w.context.limits;
  for (int i = 0; i < n; ++i) {
    const Torques& ref = w.tau_ref[static_cast<std::size_t>(i)];
    w.lower[2 * i] = -limits.max_abs_right_Nm - ref.x();
    w.upper[2 * i] = limits.max_abs_right_Nm - ref.x();
    w.lower[2 * i + 1] = -limits.max_abs_left_Nm - ref.y();
    w.upper[2 * i + 1] = limits.max_abs_left_Nm - ref.y();
  }
}

void HorizonProblem::set_present(const Eigen::VectorXd& present) noexcept { w_->z0 = present; }

void HorizonProblem::shift_reference_torques(int stride) noexcept {
  Workspace& w = *w_;
  const double f = 1.0 / stride;
  for (int i = 0; i + 1 < w.steps; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (stride == 1) {
      w.tau_ref[k] = w.tau_ref[k + 1];
    } else {
      w.tau_ref[k] += f * (w.tau_ref[k + 1] - w.tau_ref[k]);
    }
  }
}

void HorizonProblem::set_speed_weight_scale(double scale) noexcept {
  w_->speed_weight_scale = scale;
  w_->speed_scale = std::sqrt(scale);
}

double HorizonProblem::speed_weight_scale() const noexcept { return w_->speed_weight_scale; }

void HorizonProblem::Workspace::speed_rows(int i, const Pose& from, const Pose& to) {
  if (extra_rows == 0) return;
  const auto k = static_cast<std::size_t>(i);
  const predictive_detail::SampleSpeed speed = predictive_detail::sample_speed(from, to, step_s);
  Eigen::Matrix<double, 4, 6>& d = extra_d_pose[k];
  int row = rows_per_sample * i + 3;
  int e = 0;
  if (speed_row[0] || speed_row[1]) {
    const Eigen::Vector2d& ref = reference_speed[k];
    const Eigen::Vector2d weight = speed_scale * Eigen::Vector2d(sq_q_v, sq_q_omega);
    for (int j = 0; j < 2; ++j) {
      if (!speed_row[j]) continue;
      residuals[row + e] = weight[j] * (speed.value[j] - ref[j]);
      d.row(e) = weight[j] * speed.d_pose.row(j);
      ++e;
    }
  }
  if (limit_row[0] || limit_row[1]) {
    const MotionLimits& m = context.motion;
    const Eigen::Vector2d high(m.max_speed_mps, m.max_angular_speed_radps);
    const Eigen::Vector2d low(-m.max_reverse_speed_mps, -m.max_angular_speed_radps);
    for (int j = 0; j < 2; ++j) {
      if (!limit_row[j]) continue;
      const double value = speed.value[j];
      const double excess = value > high[j] ? value - high[j] : low[j] - value;
      if (excess > 0) {
        const double sign = value > high[j] ? 1.0 : -1.0;
        residuals[row + e] = sq_limit * excess;
        d.row(e) = sq_limit * sign * speed.d_pose.row(j);
      } else {
        residuals[row + e] = 0.0;
        d.row(e).setZero();
      }
      ++e;
    }
  }
}

double HorizonProblem::evaluate(const Eigen::VectorXd& u, Derivatives derivatives) noexcept {
  Workspace& w = *w_;
  const int n = w.n;
  const int steps = w.steps;
  const int nu = w.nu;
  const int rows = w.rows_per_sample;
  const bool full = derivatives == Derivatives::Full;
  w.states.col(0) = w.z0;
  for (int i = 0; i < steps; ++i) {
    const auto k = static_cast<std::size_t>(i);
    // Past the horizon (the tail) the corrections are zero: the tail only judges the state the
    // horizon leaves the robot in.
    const Torques tau = i < n ? Torques(w.tau_ref[k] + u.segment<2>(2 * i)) : w.tau_ref[k];
    if (derivatives == Derivatives::None) {
      w.predictor.step(w.states.col(i), tau, w.z_next, nullptr, nullptr);
    } else {
      // d z_{i+1} / d u = A_i d z_i / d u + B_i E_i, by the predictor's tangent step; z_i
      // depends on the first 2i corrections only.
      const int cols = full ? std::min(2 * i, nu) : 0;
      w.predictor.step_sensitivity(w.states.col(i), tau, w.z_next, w.sensitivity.leftCols(cols),
                                   w.sensitivity_next.leftCols(cols), i < n ? &w.b[k] : nullptr);
      if (full) {
        if (i < n) w.sensitivity_next.middleCols<2>(2 * i) = w.b[k];
        w.sensitivity.swap(w.sensitivity_next);
        const int next_cols = std::min(2 * (i + 1), nu);
        w.jacobian.block(rows * i, 0, 2, next_cols) =
            -w.sq_q * w.sensitivity.block(0, 0, 2, next_cols);
        w.jacobian.block(rows * i + 2, 0, 1, next_cols) =
            -w.sq_q_theta * w.sensitivity.block(2, 0, 1, next_cols);
      }
    }
    w.states.col(i + 1) = w.z_next;
    const Pose& ref = w.reference[k + 1];
    w.residuals[rows * i] = w.sq_q * (ref.x() - w.z_next[0]);
    w.residuals[rows * i + 1] = w.sq_q * (ref.y() - w.z_next[1]);
    // The orientation error on the branch chosen once per sample (see set_up): continuous in u.
    w.residuals[rows * i + 2] = w.sq_q_theta * (ref.z() - w.z_next[2] - w.theta_branch);
    if (w.extra_rows > 0) {
      w.speed_rows(i, w.states.col(i).head<3>(), w.z_next.head<3>());
      if (full) {
        // The speed rows of sample i see poses i + 1 (sensitivity, now) and i (the one before,
        // in sensitivity_next after the swap, whose first 2i columns are set).
        const int next_cols = std::min(2 * (i + 1), nu);
        const int cols = std::min(2 * i, nu);
        const auto& d = w.extra_d_pose[k];
        auto block = w.jacobian.block(rows * i + 3, 0, w.extra_rows, next_cols);
        block.noalias() =
            d.topLeftCorner(w.extra_rows, 3) * w.sensitivity.topRows<3>().leftCols(next_cols);
        block.leftCols(cols).noalias() +=
            d.block(0, 3, w.extra_rows, 3) * w.sensitivity_next.topRows<3>().leftCols(cols);
      }
    }
  }
  const int effort = rows * steps;
  const int rate = effort + nu;
  w.residuals.segment(effort, nu) = w.sq_r * u;
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Torques tau = w.tau_ref[k] + u.segment<2>(2 * i);
    const Torques previous =
        i == 0 ? w.last_applied : Torques(w.tau_ref[k - 1] + u.segment<2>(2 * i - 2));
    w.residuals.segment<2>(rate + 2 * i) = w.sq_r_rate * (tau - previous);
  }
  return 0.5 * w.residuals.squaredNorm();
}

void HorizonProblem::gradient(Eigen::VectorXd& gradient) const noexcept {
  gradient.noalias() = w_->jacobian.transpose() * w_->residuals;
}

// Backward over the prediction: lambda_n = dJ/dz_n = (pose residual term of n) +
// (dF/dz at z_n)^T lambda_{n+1}, and dJ/dtau_n = (dF/dtau at z_n)^T lambda_{n+1}; the effort and
// rate rows are constant, their part is J_c^T r_c.
bool HorizonProblem::adjoint_gradient(const Eigen::VectorXd& u,
                                      Eigen::VectorXd& gradient) noexcept {
  Workspace& w = *w_;
  const int n = w.n;
  const int steps = w.steps;
  gradient.noalias() = w.jacobian.bottomRows(2 * w.nu).transpose() * w.residuals.tail(2 * w.nu);
  w.adjoint.setZero();
  for (int i = steps - 1; i >= 0; --i) {
    const auto k = static_cast<std::size_t>(i);
    // z_{i+1}'s own residuals: r = sqrt(q) (reference - pose).
    const int row = w.rows_per_sample * i;
    w.adjoint[0] -= w.sq_q * w.residuals[row];
    w.adjoint[1] -= w.sq_q * w.residuals[row + 1];
    w.adjoint[2] -= w.sq_q_theta * w.residuals[row + 2];
    // The speed rows of sample i (z_{i+1} its later pose) and of sample i + 1 (its earlier).
    if (w.extra_rows > 0) {
      const auto e = static_cast<Eigen::Index>(w.extra_rows);
      w.adjoint.head<3>().noalias() +=
          w.extra_d_pose[k].topLeftCorner(e, 3).transpose() * w.residuals.segment(row + 3, e);
      if (i + 1 < steps) {
        w.adjoint.head<3>().noalias() += w.extra_d_pose[k + 1].block(0, 3, e, 3).transpose() *
                                         w.residuals.segment(row + w.rows_per_sample + 3, e);
      }
    }
    const Torques tau = i < n ? Torques(w.tau_ref[k] + u.segment<2>(2 * i)) : w.tau_ref[k];
    Torques d_tau;
    if (!w.predictor.step_adjoint(w.states.col(i), tau, w.adjoint, w.adjoint_next, d_tau)) {
      return false;
    }
    if (i < n) gradient.segment<2>(2 * i) += d_tau;
    w.adjoint.swap(w.adjoint_next);
  }
  return true;
}

void HorizonProblem::paper_gradient(const Eigen::VectorXd& u,
                                    Eigen::VectorXd& gradient) const noexcept {
  const Workspace& w = *w_;
  for (int i = 0; i < w.n; ++i) {
    // e(t+i+1) weighted: Q e = sqrt(Q) * residual.
    const int row = w.rows_per_sample * i;
    const Eigen::Vector3d weighted_error(w.sq_q * w.residuals[row], w.sq_q * w.residuals[row + 1],
                                         w.sq_q_theta * w.residuals[row + 2]);
    const Eigen::Matrix<double, 3, 2> jac = w.b[static_cast<std::size_t>(i)].topRows<3>();
    gradient.segment<2>(2 * i) = -jac.transpose() * weighted_error + w.r_step * u.segment<2>(2 * i);
  }
}

void HorizonProblem::project(Eigen::VectorXd& u) const noexcept {
  u = u.cwiseMax(w_->lower).cwiseMin(w_->upper);
}

int HorizonProblem::horizon() const noexcept { return w_->n; }
int HorizonProblem::steps() const noexcept { return w_->steps; }
int HorizonProblem::corrections() const noexcept { return w_->nu; }
int HorizonProblem::state_size() const noexcept { return w_->nz; }
int HorizonProblem::residual_count() const noexcept { return w_->nr; }
int HorizonProblem::rows_per_sample() const noexcept { return w_->rows_per_sample; }
std::array<bool, 2> HorizonProblem::speed_rows() const noexcept { return w_->speed_row; }
std::array<bool, 2> HorizonProblem::limit_rows() const noexcept { return w_->limit_row; }
double HorizonProblem::step_s() const noexcept { return w_->step_s; }
const Eigen::VectorXd& HorizonProblem::present_state() const noexcept { return w_->z0; }
const std::vector<Torques>& HorizonProblem::reference_torques() const noexcept {
  return w_->tau_ref;
}
const std::vector<Pose>& HorizonProblem::reference() const noexcept { return w_->reference; }
const std::vector<Eigen::Vector2d>& HorizonProblem::reference_speed() const noexcept {
  return w_->reference_speed;
}
double HorizonProblem::theta_branch() const noexcept { return w_->theta_branch; }
const Torques& HorizonProblem::last_applied() const noexcept { return w_->last_applied; }
const Eigen::VectorXd& HorizonProblem::lower_bounds() const noexcept { return w_->lower; }
const Eigen::VectorXd& HorizonProblem::upper_bounds() const noexcept { return w_->upper; }
const Eigen::VectorXd& HorizonProblem::residuals() const noexcept { return w_->residuals; }
const Eigen::MatrixXd& HorizonProblem::residual_jacobian() const noexcept { return w_->jacobian; }
const Eigen::MatrixXd& HorizonProblem::constant_hessian() const noexcept {
  return w_->hessian_constant;
}
Pose HorizonProblem::predicted_pose(int n) const noexcept { return w_->states.col(n).head<3>(); }
Eigen::Matrix<double, 3, 2> HorizonProblem::one_step_jacobian(int n) const noexcept {
  return w_->b[static_cast<std::size_t>(n)].topRows<3>();
}

}  // namespace anpc::control
