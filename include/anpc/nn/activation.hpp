#pragma once
// The bipolar sigmoid of the hidden units (eqs. 67-68):
//
//   h = f(net) = 2 / (1 + e^(-net)) - 1 = tanh(net / 2)        f'(net) = 0.5 (1 - h^2)
//
// The scalar form is tanh(net / 2), the same function. The coefficient-wise form, which the
// networks use, is eq. 67 as written: Eigen evaluates e^(-net) a packet of units at a time (SIMD),
// where std::tanh is a scalar libm call per unit (15% of a control step, docs/performance.md).
// Its absolute error against std::tanh(net / 2) is below 5e-16 everywhere (tests/nn), and it
// does not overflow: e^(-net) = inf for net < -709 gives 2 / inf - 1 = -1.

#include <Eigen/Core>
#include <cmath>

namespace anpc::nn {

/// h = 2 / (1 + e^(-net)) - 1 (eq. 67), in (-1, 1).
[[nodiscard]] inline double bipolar_sigmoid(double net) noexcept { return std::tanh(0.5 * net); }

/// f'(net) written through the unit's output h = f(net): 0.5 (1 - h^2) (eq. 68).
[[nodiscard]] inline double bipolar_sigmoid_derivative_from_output(double h) noexcept {
  return 0.5 * (1.0 - h * h);
}

/// Coefficient-wise eq. 67 (an Eigen expression, evaluated on assignment; no temporary).
template <typename Derived>
[[nodiscard]] auto bipolar_sigmoid(const Eigen::ArrayBase<Derived>& net) {
  return 2.0 / (1.0 + (-net).exp()) - 1.0;
}

/// Coefficient-wise eq. 68 from the outputs h (an Eigen expression).
template <typename Derived>
[[nodiscard]] auto bipolar_sigmoid_derivative_from_output(const Eigen::ArrayBase<Derived>& h) {
  return 0.5 * (1.0 - h.square());
}

}  // namespace anpc::nn
