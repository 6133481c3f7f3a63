// The Gauss-Newton step's own Cholesky factorisation and solve (src/control/small_cholesky.hpp)
// against Eigen::LLT and against the definition, on random symmetric positive definite matrices
// of the sizes the controller makes (2N for N = 1 .. 50), conditioned like its damped J^T J.
#include "../../src/control/small_cholesky.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cstdint>
#include <limits>
#include <string>

#include "../nn/random_values.hpp"

namespace {
using anpc::control::detail::cholesky_in_place;
using anpc::control::detail::cholesky_solve_in_place;

// J^T J + d I for a random tall J: positive definite, condition number up to about 1 / d.
Eigen::MatrixXd random_spd(Eigen::Index n, std::uint64_t seed, double damping) {
  const Eigen::MatrixXd j = anpc_test::random_matrix(3 * n / 2 + 3, n, seed);
  return j.transpose() * j + damping * Eigen::MatrixXd::Identity(n, n);
}

TEST(SmallCholesky, FactorAndSolveMatchEigenAndTheDefinition) {
  std::uint64_t seed = 1;
  for (const Eigen::Index n : {1, 2, 4, 10, 20, 37, 100}) {
    for (const double damping : {1.0, 1e-3, 1e-8}) {
      const Eigen::MatrixXd a = random_spd(n, ++seed, damping);
      Eigen::MatrixXd f = a;
      f.triangularView<Eigen::StrictlyUpper>().setConstant(7.0);  // never read
      ASSERT_TRUE(cholesky_in_place(f)) << n;
      const Eigen::MatrixXd l = f.triangularView<Eigen::Lower>();
      const Eigen::LLT<Eigen::MatrixXd> llt(a);
      // Both factors are backward stable: each differs from the exact one by about
      // eps cond(A) |L|, and each solution from the exact one by about eps cond(A) |x|.
      const Eigen::VectorXd eigenvalues = a.selfadjointView<Eigen::Lower>().eigenvalues();
      const double bound = 1e2 * std::numeric_limits<double>::epsilon() *
                           (eigenvalues.maxCoeff() / eigenvalues.minCoeff());
      const std::string where =
          std::to_string(n) + " x " + std::to_string(n) + ", damping " + std::to_string(damping);
      EXPECT_LE((l * l.transpose() - a).norm(), 1e-13 * a.norm()) << where;
      EXPECT_LE((l - Eigen::MatrixXd(llt.matrixL())).norm(), bound * l.norm()) << where;
      const Eigen::VectorXd b = anpc_test::random_vector(n, ++seed);
      Eigen::VectorXd x = b;
      cholesky_solve_in_place(f, x);
      EXPECT_LE((a * x - b).norm(), 1e-12 * a.norm() * x.norm()) << where;
      EXPECT_LE((x - llt.solve(b)).norm(), bound * x.norm()) << where;
    }
  }
}

TEST(SmallCholesky, RejectsWhatIsNotPositiveDefinite) {
  Eigen::MatrixXd a = random_spd(6, 3, 1.0);
  Eigen::MatrixXd f = a;
  f(4, 4) = -1.0;  // a negative pivot at 4 at the latest
  EXPECT_FALSE(cholesky_in_place(f));
  f = a;
  f(2, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(cholesky_in_place(f));
  f = Eigen::MatrixXd::Zero(3, 3);
  EXPECT_FALSE(cholesky_in_place(f));
  f = a;
  EXPECT_TRUE(cholesky_in_place(f));
}

}  // namespace
