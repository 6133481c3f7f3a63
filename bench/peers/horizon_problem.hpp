#pragma once
// The predictive controller's problem of one sample
// (include/anpc/control/predictive_controller.hpp: J1 of eq. 52 with the tail, rate, speed and
// limit terms) through the nominal predictor or the neural one (neural_step.hpp), written once as
// a template on the scalar so that other solvers can differentiate it automatically (Ceres's
// Jets): the same residuals, in the same order, as control::HorizonProblem::evaluate. The data
// of a sample come from the controller's problem after its set-up (load()); tests/peers/ checks
// the residuals and their Jacobian against the controller's.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "anpc/control/nominal_predictor.hpp"
#include "anpc/control/predictive_controller.hpp"
#include "anpc/control/predictor.hpp"
#include "neural_step.hpp"

namespace anpc::peers {

/// The nominal model's constants: the gains of eqs. 8-9 and the quadrature of its x, y.
struct NominalModel {
  double linear_gain = 0.0;   ///< a_v = linear_gain (tau_R + tau_L)
  double angular_gain = 0.0;  ///< a_w = angular_gain (tau_L - tau_R)
  double sample_time_s = 0.5;
  int panels = 2;

  static NominalModel of(const control::NominalPredictor& predictor);
};

/// control::NominalPredictor::step for any scalar: z = (x, y, theta, v, omega) over one sample
/// under constant torques (eqs. 4, 8, 9), x and y by the composite 4-point Gauss-Legendre rule
/// (src/control/nominal_predictor.cpp, the same nodes and the same order of operations).
template <typename T>
void nominal_step(const NominalModel& m, const T* z, const T& tau_right, const T& tau_left,
                  T* z_next) {
  using std::cos;
  using std::sin;
  constexpr double kNode[4] = {0.5 - 0.5 * 0.8611363115940526, 0.5 - 0.5 * 0.3399810435848563,
                               0.5 + 0.5 * 0.3399810435848563, 0.5 + 0.5 * 0.8611363115940526};
  constexpr double kWeight[4] = {0.5 * 0.3478548451374538, 0.5 * 0.6521451548625461,
                                 0.5 * 0.6521451548625461, 0.5 * 0.3478548451374538};
  const double ts = m.sample_time_s;
  const T a_v = m.linear_gain * (tau_right + tau_left);
  const T a_w = m.angular_gain * (tau_left - tau_right);
  T x = z[0], y = z[1];
  const double h = ts / m.panels;
  for (int panel = 0; panel < m.panels; ++panel) {
    for (int node = 0; node < 4; ++node) {
      const double s = (panel + kNode[node]) * h;
      const double w = h * kWeight[node];
      const T v = z[3] + a_v * s;
      const T theta = z[2] + z[4] * s + 0.5 * a_w * s * s;
      x += w * v * cos(theta);
      y += w * v * sin(theta);
    }
  }
  z_next[0] = x;
  z_next[1] = y;
  z_next[2] = z[2] + z[4] * ts + 0.5 * a_w * ts * ts;
  z_next[3] = z[3] + a_v * ts;
  z_next[4] = z[4] + a_w * ts;
}

/// One sample's problem: minimise 1/2 |r(u)|^2 over the 2N corrections u within [lower, upper].
struct HorizonProblem {
  /// The cost's shape from the controller's settings (allocates once), through the nominal model.
  HorizonProblem(const control::PredictiveController& controller, const NominalModel& model);
  /// The same through the neural model (whose identifier model must outlive the problem).
  HorizonProblem(const control::PredictiveController& controller, const NeuralModel& model);
  /// Through the controller's predictor: a NominalPredictor's model or a PostureIdentifier's
  /// (NeuralModel::of, which throws for a form it does not support); std::invalid_argument for
  /// any other predictor.
  HorizonProblem(const control::PredictiveController& controller,
                 const control::Predictor& predictor);
  /// The sample's data from the controller's horizon problem after its set-up (in a
  /// HorizonSolver's solve, or after a step); allocates nothing.
  void load(const control::HorizonProblem& problem);

  /// r(u) (residual_count entries): the pose errors of the N + tail samples, each followed by
  /// its speed and limit rows, then the effort rows sqrt(r) u and the rate rows.
  template <typename T>
  bool residuals(const T* u, T* r) const;
  /// 1/2 |r(u)|^2.
  [[nodiscard]] double cost(const Eigen::VectorXd& u) const;

  int horizon = 0;          ///< N
  int steps = 0;            ///< N + tail
  int rows_per_sample = 3;  ///< the pose, then the speed and limit rows that are on
  int residual_count = 0;
  NominalModel model;                 ///< the step, unless `neural` is set
  std::optional<NeuralModel> neural;  ///< the step when set
  int state_size = 5;                 ///< entries of z
  double sample_time_s = 0.5;         ///< the controller's, as its speed rows read it
  double sq_q = 0, sq_q_theta = 0, sq_r = 0, sq_r_rate = 0, sq_limit = 0;
  Eigen::Vector2d sq_speed{0, 0};       ///< sqrt(q_v), sqrt(q_omega) at this sample's scale
  Eigen::Vector2d sq_speed_full{0, 0};  ///< sqrt(q_v), sqrt(q_omega)
  std::array<bool, 2> speed_row{}, limit_row{};
  Eigen::Vector2d high{0, 0}, low{0, 0};  ///< the speed limits (v, omega)

  Eigen::VectorXd z0;                            // state_size
  std::vector<Torques> tau_ref;                  // N + tail
  std::vector<Pose> reference;                   // N + tail + 1
  std::vector<Eigen::Vector2d> reference_speed;  // N + tail
  double theta_branch = 0.0;
  Torques last_applied = Torques::Zero();
  Eigen::VectorXd lower, upper;  // 2N

 private:
  HorizonProblem(const control::PredictiveController& controller, const NominalModel& nominal,
                 const std::optional<NeuralModel>& neural_model);
  /// residuals() with the model step `step`, the states in buffers of `Capacity` entries.
  template <int Capacity, typename T, typename Step>
  bool residuals_through(const T* u, T* r, const Step& step) const;
};

template <typename T>
bool HorizonProblem::residuals(const T* u, T* r) const {
  if (neural) {
    return residuals_through<NeuralModel::kMaxState>(
        u, r, [this](const T* z, const T& tau_right, const T& tau_left, T* next) {
          neural_step(*neural, z, tau_right, tau_left, next);
        });
  }
  return residuals_through<5>(u, r,
                              [this](const T* z, const T& tau_right, const T& tau_left, T* next) {
                                nominal_step(model, z, tau_right, tau_left, next);
                              });
}

template <int Capacity, typename T, typename Step>
bool HorizonProblem::residuals_through(const T* u, T* r, const Step& step) const {
  using std::cos;
  using std::sin;
  const double ts = sample_time_s;
  std::array<T, Capacity> z, next;
  for (int k = 0; k < state_size; ++k) z[k] = T(z0[k]);
  for (int i = 0; i < steps; ++i) {
    const auto k = static_cast<std::size_t>(i);
    // Past the horizon (the tail) the corrections are zero.
    T tau_right(tau_ref[k].x()), tau_left(tau_ref[k].y());
    if (i < horizon) {
      tau_right += u[2 * i];
      tau_left += u[2 * i + 1];
    }
    step(z.data(), tau_right, tau_left, next.data());
    const Pose& ref = reference[k + 1];
    T* row = r + rows_per_sample * i;
    row[0] = sq_q * (ref.x() - next[0]);
    row[1] = sq_q * (ref.y() - next[1]);
    row[2] = sq_q_theta * (ref.z() - next[2] - theta_branch);
    // The sample's speeds from its two poses (v along the mean heading, omega).
    const T mid = 0.5 * (z[2] + next[2]);
    const T c = cos(mid) / ts;
    const T s = sin(mid) / ts;
    const std::array<T, 2> speed{(next[0] - z[0]) * c + (next[1] - z[1]) * s,
                                 (next[2] - z[2]) / ts};
    int e = 3;
    for (int j = 0; j < 2; ++j) {
      if (speed_row[j]) row[e++] = sq_speed[j] * (speed[j] - reference_speed[k][j]);
    }
    for (int j = 0; j < 2; ++j) {
      if (!limit_row[j]) continue;
      const T excess = speed[j] > high[j] ? speed[j] - high[j] : low[j] - speed[j];
      row[e++] = excess > 0.0 ? T(sq_limit * excess) : T(0.0);
    }
    std::copy_n(next.begin(), state_size, z.begin());
  }
  const int effort = rows_per_sample * steps;
  const int rate = effort + 2 * horizon;
  for (int a = 0; a < 2 * horizon; ++a) r[effort + a] = sq_r * u[a];
  for (int i = 0; i < horizon; ++i) {
    const auto k = static_cast<std::size_t>(i);
    for (int j = 0; j < 2; ++j) {
      const T tau = tau_ref[k][j] + u[2 * i + j];
      const T previous = i == 0 ? T(last_applied[j]) : T(tau_ref[k - 1][j] + u[2 * i - 2 + j]);
      r[rate + 2 * i + j] = sq_r_rate * (tau - previous);
    }
  }
  return true;
}

}  // namespace anpc::peers
