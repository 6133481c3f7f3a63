#pragma once
// The one shared helper that checks analytic derivatives against central finite differences.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>

namespace anpc_test {

/// Central-difference Jacobian of f: R^n -> R^m at x, step h relative to max(1, |x_i|).
inline Eigen::MatrixXd central_difference_jacobian(
    const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x,
    double h = 1e-6) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd J(f0.size(), x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double step = h * std::max(1.0, std::abs(x[i]));
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += step;
    xm[i] -= step;
    J.col(i) = (f(xp) - f(xm)) / (2.0 * step);
  }
  return J;
}

/// Gradient of a scalar function by central differences.
inline Eigen::VectorXd central_difference_gradient(
    const std::function<double(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x,
    double h = 1e-6) {
  return central_difference_jacobian(
             [&](const Eigen::VectorXd& v) { return Eigen::VectorXd::Constant(1, f(v)); }, x, h)
      .row(0)
      .transpose();
}

/// Succeeds when |analytic - numeric| <= abs_tol + rel_tol * max|numeric| element-wise.
inline ::testing::AssertionResult derivative_matches(const Eigen::MatrixXd& analytic,
                                                     const Eigen::MatrixXd& numeric,
                                                     double rel_tol = 1e-6, double abs_tol = 1e-9) {
  if (analytic.rows() != numeric.rows() || analytic.cols() != numeric.cols()) {
    return ::testing::AssertionFailure() << "shape " << analytic.rows() << "x" << analytic.cols()
                                         << " vs " << numeric.rows() << "x" << numeric.cols();
  }
  const double scale = numeric.cwiseAbs().maxCoeff();
  const double worst = (analytic - numeric).cwiseAbs().maxCoeff();
  if (analytic.allFinite() && worst <= abs_tol + rel_tol * scale) {
    return ::testing::AssertionSuccess();
  }
  std::ostringstream out;
  Eigen::IOFormat fmt(8, 0, ", ", "\n", "  [", "]");
  out << "max error " << worst << " > " << abs_tol << " + " << rel_tol << " * " << scale
      << "\nanalytic =\n"
      << analytic.format(fmt) << "\nfinite differences =\n"
      << numeric.format(fmt);
  return ::testing::AssertionFailure() << out.str();
}

/// Checks an analytic Jacobian of f at x against central differences.
inline ::testing::AssertionResult check_jacobian(
    const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x,
    const Eigen::MatrixXd& analytic, double rel_tol = 1e-6, double abs_tol = 1e-9,
    double h = 1e-6) {
  return derivative_matches(analytic, central_difference_jacobian(f, x, h), rel_tol, abs_tol);
}

}  // namespace anpc_test
