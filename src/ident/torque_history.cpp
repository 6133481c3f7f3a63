#include "anpc/ident/torque_history.hpp"

#include <Eigen/Cholesky>
#include <cmath>

namespace anpc::ident {

namespace {

// The regressors of sample k with history h: 1, tau(k), o(k-1), tau(k-1), ..., tau(k-h).
Eigen::VectorXd regressors(const PreparedSet& set, Eigen::Index k, int h) {
  Eigen::VectorXd x(6 + 2 * h);
  x[0] = 1.0;
  x.segment<2>(1) = set.torque.col(k);
  x.segment<3>(3) = set.increment.col(k - 1);
  x.tail(2 * h) = previous_torques(set, k, h);
  return x;
}

// The samples every history can use: from kMaxTorqueHistory on.
constexpr Eigen::Index kFirst = kMaxTorqueHistory;

}  // namespace

TorqueHistoryChoice choose_torque_history(const PreparedSet& training,
                                          const PreparedSet& validation) {
  const Eigen::Index n = training.samples() - kFirst, m = validation.samples() - kFirst;
  const Eigen::Index most = 6 + 2 * kMaxTorqueHistory;
  TorqueHistoryChoice choice;
  if (n < 2 * most || m < most) return choice;
  Eigen::Vector3d spread = Eigen::Vector3d::Zero();
  for (Eigen::Index k = kFirst; k < validation.samples(); ++k) {
    spread += validation.target.col(k).cwiseAbs2();
  }
  const Eigen::Vector3d mean = validation.target.rightCols(m).rowwise().mean();
  spread = (spread / static_cast<double>(m) - mean.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
  const Eigen::Vector3d floor = kTorqueHistoryFloor * spread;
  bool settled = false;
  for (int h = 1; h <= kMaxTorqueHistory; ++h) {
    const Eigen::Index p = 6 + 2 * h;
    Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(p, p);
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(p, kOutputs);
    for (Eigen::Index k = kFirst; k < training.samples(); ++k) {
      const Eigen::VectorXd x = regressors(training, k, h);
      normal.selfadjointView<Eigen::Lower>().rankUpdate(x);
      rhs.noalias() += x * training.target.col(k).transpose();
    }
    normal.diagonal().array() += 1e-12 * (1.0 + normal.diagonal().array());
    // The LDLT reads the lower triangle, the one rankUpdate fills.
    const Eigen::MatrixXd weights = normal.ldlt().solve(rhs);  // p x 3
    Eigen::Vector3d square = Eigen::Vector3d::Zero();
    for (Eigen::Index k = kFirst; k < validation.samples(); ++k) {
      const Eigen::Vector3d e =
          weights.transpose() * regressors(validation, k, h) - validation.target.col(k);
      square += e.cwiseAbs2();
    }
    const Eigen::Vector3d rms = (square / static_cast<double>(m)).cwiseSqrt();
    choice.residual_rms[static_cast<std::size_t>(h - 1)] = rms;
    if (h == 1 || settled) continue;
    const Eigen::Vector3d before =
        choice.residual_rms[static_cast<std::size_t>(h - 2)].cwiseMax(floor);
    const double gain = (rms.cwiseMax(floor).array() / before.array()).minCoeff();
    if (gain < kTorqueHistoryGain) {
      choice.torque_history = h;
    } else {
      settled = true;
    }
  }
  return choice;
}

}  // namespace anpc::ident
