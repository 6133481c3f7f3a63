#pragma once
// The posture identifier's one-step map z -> z_next (ident::IdentifierStep::step, through
// ident::step_forward) written once as a template on the scalar, so that other solvers can
// differentiate the horizon through the neural predictor automatically (Ceres's Jets): the raw
// input G(k) of the increment form (ident::raw_input), its scaling, the network step
// (nn::ElmanNetwork::forward_step, eqs. 65, 67, 11), the context update (update_context, eq. 12),
// the output unscaled and the pose composed in arc coordinates (ident::next_pose). The weights
// are read from the model at every step, so the online adaptation's changes are seen as they
// happen. Only the default form (increment, arc coordinates) is supported. tests/peers/ checks
// the value against PostureIdentifier::step and the Jacobian against its step_sensitivity.

#include <array>
#include <cmath>

#include "anpc/ident/model.hpp"
#include "anpc/ident/step.hpp"
#include "anpc/plant/kinematics.hpp"

namespace anpc::peers {

/// The identifier's model as the template reads it: the weights stay in `model`.
struct NeuralModel {
  /// The most hidden units the template's stack buffers hold.
  static constexpr int kMaxHidden = 16;
  /// The most entries of z: pose, o(k-1), tau(k-1), ctx(k) (ident::StateLayout).
  static constexpr int kMaxState = 8 + kMaxHidden;

  const ident::IdentifierModel* model = nullptr;  ///< not owned; must outlive this
  ident::StateLayout layout;
  bool direct = false;  ///< the network has the direct connection D

  /// Throws std::invalid_argument unless `model` is valid, of the increment form in arc
  /// coordinates, with at most kMaxHidden hidden units.
  static NeuralModel of(const ident::IdentifierModel& model);
  [[nodiscard]] int state_size() const { return static_cast<int>(layout.size); }
};

/// ident::IdentifierStep::step for any scalar: z and z_next (m.state_size() entries each, not
/// aliased) in the layout of ident::StateLayout, under the torques (tau_right, tau_left).
template <typename T>
void neural_step(const NeuralModel& m, const T* z, const T& tau_right, const T& tau_left,
                 T* z_next) {
  using std::cos;
  using std::exp;
  using std::sin;
  constexpr int kInputs = 7;  // ident::input_count(ModelForm::Increment)
  constexpr int kOut = static_cast<int>(ident::kOutputs);
  const nn::ElmanNetwork& net = m.model->network;
  const nn::ElmanLayout& at = net.layout();
  const ident::Scaling& sc = m.model->scaling;
  const double* p = net.parameters().data();
  const int nh = static_cast<int>(m.layout.hidden);
  const T* context = z + m.layout.context;
  const T* increment = z + m.layout.increment;
  const T* previous_tau = z + m.layout.previous_torque;

  // G(k) = [tau(k), o(k-1), tau(k-1)] (ident::raw_input), scaled: (raw - offset) / scale.
  const std::array<T, kInputs> raw{tau_right,    tau_left,        increment[0],   increment[1],
                                   increment[2], previous_tau[0], previous_tau[1]};
  std::array<T, kInputs> g;
  for (int i = 0; i < kInputs; ++i) g[i] = (raw[i] - sc.input_offset[i]) / sc.input_scale[i];

  // Eqs. 65, 67: h = f(VH G + VC ctx + Vb), f in the form of nn::bipolar_sigmoid (activation.hpp).
  // The blocks are column-major (nn::ElmanLayout).
  std::array<T, NeuralModel::kMaxHidden> h;
  for (int j = 0; j < nh; ++j) {
    T net_j(p[at.vb + j]);
    for (int i = 0; i < kInputs; ++i) net_j += p[at.vh + i * nh + j] * g[i];
    for (int c = 0; c < nh; ++c) net_j += p[at.vc + c * nh + j] * context[c];
    h[j] = 2.0 / (1.0 + exp(-net_j)) - 1.0;
  }
  // Eq. 11: O = W h + Wb (+ D G), then unscaled: o(k) = O .* scale + offset.
  std::array<T, kOut> o;
  for (int k = 0; k < kOut; ++k) {
    T out(p[at.wb + k]);
    for (int j = 0; j < nh; ++j) out += p[at.w + j * kOut + k] * h[j];
    if (m.direct) {
      for (int i = 0; i < kInputs; ++i) out += p[at.d + i * kOut + k] * g[i];
    }
    o[k] = out * sc.output_scale[k] + sc.output_offset[k];
  }
  // ident::next_pose, arc coordinates: the chord (u, w) in the frame at mid-sample, u = arc
  // length * sinc(dtheta / 2).
  const T half = 0.5 * o[2];
  const T phi = z[2] + half;
  const T u = o[0] * plant::chord_per_arc_of(half);
  const T c = cos(phi), s = sin(phi);
  z_next[0] = z[0] + (c * u - s * o[1]);
  z_next[1] = z[1] + (s * u + c * o[1]);
  z_next[2] = z[2] + o[2];
  for (int k = 0; k < kOut; ++k) z_next[m.layout.increment + k] = o[k];
  z_next[m.layout.previous_torque] = tau_right;
  z_next[m.layout.previous_torque + 1] = tau_left;
  // Eq. 12: ctx(k+1) = alpha .* ctx(k) + beta .* h(k).
  for (int unit = 0; unit < nh; ++unit) {
    z_next[m.layout.context + unit] =
        net.alpha()[unit] * context[unit] + net.beta()[unit] * h[unit];
  }
}

}  // namespace anpc::peers
