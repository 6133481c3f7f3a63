#pragma once
// Additive disturbances on the two accelerations of the plant (eqs. 8-9, docs/paper-notes.md
// sec. 1).
// Each channel is a sum of constant, step and sinusoid terms; the plant integrates them in
// closed form, so they cost nothing in accuracy.

#include <Eigen/Core>
#include <vector>

namespace anpc::plant {

/// One additive term of a disturbance channel. Units: [m/s^2] on the linear channel,
/// [rad/s^2] on the angular channel.
struct DisturbanceTerm {
  enum class Kind { Constant, Step, Sine };
  Kind kind = Kind::Constant;
  double amplitude = 0.0;        ///< value of a constant or step, peak of a sinusoid
  double frequency_radps = 0.0;  ///< sinusoid: a sin(w t + phase)
  double phase_rad = 0.0;        ///< sinusoid phase
  double start_s = 0.0;          ///< step: the term is `amplitude` from this time on

  [[nodiscard]] static DisturbanceTerm constant(double a) { return {Kind::Constant, a, 0, 0, 0}; }
  [[nodiscard]] static DisturbanceTerm step(double a, double start) {
    return {Kind::Step, a, 0, 0, start};
  }
  [[nodiscard]] static DisturbanceTerm sine(double a, double w, double phase = 0.0) {
    return {Kind::Sine, a, w, phase, 0};
  }

  /// d(t), its integral D1(t) = int_0^t d and double integral D2(t) = int_0^t D1, in closed form.
  [[nodiscard]] double value(double t) const;
  [[nodiscard]] double integral(double t) const;
  [[nodiscard]] double double_integral(double t) const;
  /// (D1(t), D2(t)) at once; a sinusoid costs one sine-cosine pair instead of two calls.
  [[nodiscard]] Eigen::Vector2d integrals(double t) const;
  /// Whether the term is smooth everywhere (a step is not: the plant integrates across its
  /// start in two pieces).
  [[nodiscard]] bool smooth() const { return kind != Kind::Step; }
};

/// d(t) = (d_v(t), d_omega(t)), added to (v_dot, omega_dot).
struct Disturbance {
  std::vector<DisturbanceTerm> linear;   ///< added to v_dot [m/s^2]
  std::vector<DisturbanceTerm> angular;  ///< added to omega_dot [rad/s^2]

  [[nodiscard]] static Disturbance none() { return {}; }
  /// The paper's tau_d = [0.01 sin(2t), 0.01 sin(2t)] (section IV).
  [[nodiscard]] static Disturbance paper() {
    return {{DisturbanceTerm::sine(0.01, 2.0)}, {DisturbanceTerm::sine(0.01, 2.0)}};
  }
  [[nodiscard]] bool empty() const { return linear.empty() && angular.empty(); }

  [[nodiscard]] Eigen::Vector2d value(double t) const;
  [[nodiscard]] Eigen::Vector2d integral(double t) const;
  [[nodiscard]] Eigen::Vector2d double_integral(double t) const;
};

}  // namespace anpc::plant
