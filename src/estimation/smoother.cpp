#include "anpc/estimation/smoother.hpp"

#include <Eigen/Cholesky>
#include <stdexcept>

namespace anpc::estimation {

std::vector<Pose> smooth_poses(control::Predictor& model, const EstimatorSettings& settings,
                               const Log& log) {
  const std::size_t n = log.torque.size();
  if (log.pose.size() != n + 1) {
    throw std::invalid_argument("smooth_poses: expected one pose more than torques");
  }
  if (!log.wheel_speeds.empty() && log.wheel_speeds.size() != n + 1) {
    throw std::invalid_argument("smooth_poses: expected as many wheel speeds as poses");
  }
  if (!log.pose[0].allFinite()) throw std::invalid_argument("smooth_poses: the first pose is lost");
  EstimatorSettings forward = settings;
  forward.kind = EstimatorKind::Ekf;
  forward.delay_samples = 0;
  StateEstimator filter(forward, model);
  const int nz = model.state_size();

  // Forward: the filtered state and covariance at each sample, and the one-step predictions.
  std::vector<Eigen::VectorXd> filtered(n + 1), predicted(n + 1);
  std::vector<Eigen::MatrixXd> filtered_cov(n + 1), predicted_cov(n + 1), transition(n);
  filter.reset(log.pose[0]);
  Eigen::VectorXd next(nz);
  Eigen::MatrixXd a(nz, nz), b(nz, 2);
  for (std::size_t k = 0; k <= n; ++k) {
    plant::Measurement m;
    m.pose = log.pose[k];
    if (!log.wheel_speeds.empty() && k > 0) {
      m.has_wheel_speeds = true;
      m.wheel_speeds_radps = log.wheel_speeds[k];
    }
    if (k > 0) {
      // The prediction the filter is about to make, with the Jacobian the backward pass needs.
      model.step(filtered[k - 1], log.torque[k - 1], next, &a, &b);
      transition[k - 1] = a;
    }
    (void)filter.update(m, k > 0 ? log.torque[k - 1] : Torques::Zero());
    filtered[k] = filter.state();
    filtered_cov[k] = filter.covariance();
    if (k > 0) {
      predicted[k] = next;
      predicted_cov[k] = filter.last_predicted_covariance();
    }
  }

  // Backward (Rauch-Tung-Striebel): x_s(k) = x(k) + C (x_s(k+1) - x^-(k+1)),
  // C = P(k) A^T (P^-(k+1))^-1.
  std::vector<Pose> out(n + 1);
  Eigen::VectorXd smoothed = filtered[n];
  out[n] = smoothed.head<3>();
  for (std::size_t k = n; k-- > 0;) {
    const Eigen::MatrixXd cross = filtered_cov[k] * transition[k].transpose();
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(predicted_cov[k + 1]);
    Eigen::VectorXd difference = smoothed - predicted[k + 1];
    // The heading is continuous in the state; the branch of the difference is the short one.
    difference[2] = wrap_angle(difference[2]);
    smoothed = filtered[k] + cross * ldlt.solve(difference);
    out[k] = smoothed.head<3>();
  }
  return out;
}

}  // namespace anpc::estimation
