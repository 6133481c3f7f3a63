#pragma once
// Seeded random test values for the network tests.

#include <Eigen/Core>
#include <cstdint>
#include <random>

namespace anpc_test {

/// Uniform entries in (-scale, scale), the same for the same seed.
inline Eigen::MatrixXd random_matrix(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed,
                                     double scale = 1.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(-scale, scale);
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = uniform(rng);
  return m;
}

inline Eigen::VectorXd random_vector(Eigen::Index size, std::uint64_t seed, double scale = 1.0) {
  return random_matrix(size, 1, seed, scale);
}

}  // namespace anpc_test
