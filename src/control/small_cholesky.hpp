#pragma once
// Cholesky factorisation and solve for the small dense systems of the Gauss-Newton step
// (2N x 2N, N <= 50), in place and allocation-free. Column by column, so that every inner loop
// is a contiguous axpy or dot product: at 10 x 10, Eigen's LLT spent most of its time setting up
// blocks (docs/performance.md). Internal to the library; tests/control/small_cholesky_test.cpp
// checks it against Eigen::LLT.

#include <Eigen/Core>
#include <cmath>

namespace anpc::control::detail {

/// Overwrites the lower triangle of `a` (n x n, column-major, only its lower triangle read) with
/// L, a = L L^T. False when a pivot is not positive and finite (a is then partly overwritten).
inline bool cholesky_in_place(Eigen::MatrixXd& a) noexcept {
  const Eigen::Index n = a.rows();
  double* const m = a.data();
  for (Eigen::Index j = 0; j < n; ++j) {
    double* const column = m + j * n;
    // Column j below the diagonal, less sum_k L(j, k) L(j:, k) over the earlier columns.
    for (Eigen::Index k = 0; k < j; ++k) {
      const double* const earlier = m + k * n;
      const double weight = earlier[j];
      for (Eigen::Index i = j; i < n; ++i) column[i] -= weight * earlier[i];
    }
    const double pivot = column[j];
    if (!(pivot > 0.0) || !std::isfinite(pivot)) return false;
    const double d = std::sqrt(pivot);
    column[j] = d;
    const double inverse = 1.0 / d;
    for (Eigen::Index i = j + 1; i < n; ++i) column[i] *= inverse;
  }
  return true;
}

/// Solves L L^T x = b in place (x holds b on entry), L from cholesky_in_place.
inline void cholesky_solve_in_place(const Eigen::MatrixXd& l, Eigen::VectorXd& x) noexcept {
  const Eigen::Index n = l.rows();
  const double* const m = l.data();
  double* const v = x.data();
  // L y = b, by columns: y_j, then b(j+1:) -= y_j L(j+1:, j).
  for (Eigen::Index j = 0; j < n; ++j) {
    const double* const column = m + j * n;
    const double y = v[j] / column[j];
    v[j] = y;
    for (Eigen::Index i = j + 1; i < n; ++i) v[i] -= y * column[i];
  }
  // L^T x = y, by rows of L^T (columns of L): x_j = (y_j - L(j+1:, j) . x(j+1:)) / L(j, j).
  for (Eigen::Index j = n - 1; j >= 0; --j) {
    const double* const column = m + j * n;
    double sum = v[j];
    for (Eigen::Index i = j + 1; i < n; ++i) sum -= column[i] * v[i];
    v[j] = sum / column[j];
  }
}

}  // namespace anpc::control::detail
