#pragma once
// Eigen-aware assertion: on failure prints both matrices and their difference.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <sstream>

namespace anpc_test {

template <typename A, typename B>
::testing::AssertionResult matrices_near(const char* a_expr, const char* b_expr, const char*,
                                         const Eigen::MatrixBase<A>& a,
                                         const Eigen::MatrixBase<B>& b, double tolerance) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure()
           << a_expr << " is " << a.rows() << "x" << a.cols() << " but " << b_expr << " is "
           << b.rows() << "x" << b.cols();
  }
  const double worst =
      (a.template cast<double>() - b.template cast<double>()).cwiseAbs().maxCoeff();
  if (worst <= tolerance && a.allFinite() && b.allFinite()) return ::testing::AssertionSuccess();
  Eigen::IOFormat fmt(Eigen::FullPrecision, 0, ", ", "\n", "  [", "]");
  std::ostringstream out;
  out << "max |" << a_expr << " - " << b_expr << "| = " << worst << " > " << tolerance << "\n"
      << a_expr << " =\n"
      << a.format(fmt) << "\n"
      << b_expr << " =\n"
      << b.format(fmt) << "\ndifference =\n"
      << (a - b).format(fmt);
  return ::testing::AssertionFailure() << out.str();
}

}  // namespace anpc_test

/// EXPECT_MATRIX_NEAR(a, b, tol): every |a_ij - b_ij| <= tol, with a printout on failure.
#define EXPECT_MATRIX_NEAR(a, b, tol) EXPECT_PRED_FORMAT3(::anpc_test::matrices_near, a, b, tol)
#define ASSERT_MATRIX_NEAR(a, b, tol) ASSERT_PRED_FORMAT3(::anpc_test::matrices_near, a, b, tol)
