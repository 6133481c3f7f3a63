// The horizon problem of the predictive controller: its set-up for a sample, the prediction of
// J1 with the residual Jacobian, the gradients (exact, by the adjoint, the paper's) and J^T J.
#include <algorithm>
#include <cmath>
#include <limits>

#include "anpc/control/predictive_controller.hpp"
#include "predictive_internal.hpp"
#include "small_cholesky.hpp"

namespace anpc::control {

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
      reference_speed_[k] =
          predictive_detail::sample_speed(reference_[k], reference_[k + 1], step_s_).value;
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
  const predictive_detail::SampleSpeed speed = predictive_detail::sample_speed(from, to, ts);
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

}  // namespace anpc::control
