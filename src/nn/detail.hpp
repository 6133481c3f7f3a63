#pragma once
// Helpers shared by the networks' sources (not installed).

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "anpc/nn/activation.hpp"

namespace anpc::nn::detail {

/// SplitMix64: a tiny seeded generator whose draws are the same on every platform and standard
/// library (std::uniform_real_distribution is not), so a seed names one network everywhere.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  /// Uniform in the open interval (0, 1).
  double open_unit() { return (static_cast<double>(next() >> 11) + 0.5) * 0x1.0p-53; }
  /// Uniform in (-bound, bound).
  double symmetric(double bound) { return bound * (2.0 * open_unit() - 1.0); }

 private:
  std::uint64_t state_;
};

/// Glorot/Xavier uniform: keeps the variance of the signal roughly constant through the layer, so
/// the tanh units start in their linear range.
inline void fill_glorot_uniform(Eigen::Ref<Eigen::MatrixXd> m, Eigen::Index fan_in,
                                Eigen::Index fan_out, SplitMix64& rng) {
  const double bound = std::sqrt(6.0 / static_cast<double>(fan_in + fan_out));
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) m(i, j) = rng.symmetric(bound);
}

/// out += A diag(s) B, without a temporary. Plain loops: Eigen's coefficient-based product would
/// evaluate A diag(s) into a heap temporary, and its blocked kernels cost more than the
/// arithmetic at the networks' small sizes.
template <typename A, typename S, typename B>
void add_scaled_product(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<S>& s,
                        const Eigen::MatrixBase<B>& b, Eigen::Ref<Eigen::MatrixXd> out) {
  for (Eigen::Index i = 0; i < b.cols(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      const double c = s.coeff(j) * b.coeff(j, i);
      for (Eigen::Index k = 0; k < a.rows(); ++k) out.coeffRef(k, i) += c * a.coeff(k, j);
    }
  }
}

/// The forward pass of both networks with every size known at compile time, so that the products
/// unroll into SIMD code (the dynamic forms spend most of their time on loop set-up at the
/// networks' sizes): h = f(V g + VC c + Vb) (eqs. 65, 67; no VC term when `vc` is null),
/// o = W h + Wb + D g (eq. 11; no D term when `d` is null). Column-major blocks, as the layouts
/// store them.
template <int NI, int NH, int NO>
void forward_fixed(const double* v, const double* vc, const double* vb, const double* w,
                   const double* wb, const double* d, const double* input, const double* context,
                   double* hidden, double* output) noexcept {
  using Hidden = Eigen::Matrix<double, NH, 1>;
  using Output = Eigen::Matrix<double, NO, 1>;
  const Eigen::Map<const Eigen::Matrix<double, NI, 1>> g(input);
  Eigen::Map<Hidden> h(hidden);
  Eigen::Map<Output> o(output);
  h.noalias() = Eigen::Map<const Eigen::Matrix<double, NH, NI>>(v) * g;
  if (vc != nullptr) {
    h.noalias() +=
        Eigen::Map<const Eigen::Matrix<double, NH, NH>>(vc) * Eigen::Map<const Hidden>(context);
  }
  h += Eigen::Map<const Hidden>(vb);
  h = bipolar_sigmoid(h.array()).matrix();
  o.noalias() = Eigen::Map<const Eigen::Matrix<double, NO, NH>>(w) * h;
  o += Eigen::Map<const Output>(wb);
  if (d != nullptr) o.noalias() += Eigen::Map<const Eigen::Matrix<double, NO, NI>>(d) * g;
}

}  // namespace anpc::nn::detail
