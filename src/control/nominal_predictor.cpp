#include "anpc/control/nominal_predictor.hpp"

#include <cmath>
#include <stdexcept>

namespace anpc::control {

namespace {
constexpr double kGaussNode[4] = {0.5 - 0.5 * 0.8611363115940526, 0.5 - 0.5 * 0.3399810435848563,
                                  0.5 + 0.5 * 0.3399810435848563, 0.5 + 0.5 * 0.8611363115940526};
constexpr double kGaussWeight[4] = {0.5 * 0.3478548451374538, 0.5 * 0.6521451548625461,
                                    0.5 * 0.6521451548625461, 0.5 * 0.3478548451374538};

/// Calls f(s, w) for the nodes s and weights w of the composite 4-point Gauss-Legendre rule over
/// [0, ts] with `panels` panels (the plant's quadrature).
template <typename F>
void for_each_node(int panels, double ts, F&& f) {
  const double h = ts / panels;
  for (int panel = 0; panel < panels; ++panel) {
    for (int node = 0; node < 4; ++node) f((panel + kGaussNode[node]) * h, h * kGaussWeight[node]);
  }
}

/// (a_v, a_w): the accelerations the torques give, a_v = gv (tau_R + tau_L),
/// a_w = gw (tau_L - tau_R).
Eigen::Vector2d accelerations(const plant::Parameters& p, const Torques& tau) {
  return {p.linear_gain() * (tau.x() + tau.y()), p.angular_gain() * (tau.y() - tau.x())};
}
}  // namespace

NominalPredictor::NominalPredictor(Settings settings) : settings_(settings) {
  settings_.parameters.validate();
  if (!(settings_.sample_time_s > 0.0) || !std::isfinite(settings_.sample_time_s)) {
    throw std::invalid_argument("nominal predictor: sample_time_s must be finite and positive");
  }
  if (settings_.panels < 1 || settings_.panels > 64) {
    throw std::invalid_argument("nominal predictor: panels must be in [1, 64]");
  }
}

void NominalPredictor::reset(const Pose& initial) {
  state_ << initial.x(), initial.y(), initial.z(), 0.0, 0.0;
  previous_pose_ = initial;
  have_previous_ = false;
}

void NominalPredictor::observe(const Pose& measured, const Torques& last_applied) noexcept {
  if (!last_applied.allFinite()) return;  // keep the last estimate
  if (!measured.allFinite()) {
    // A sample without a usable measurement: coast on the model, so that the next measurement
    // is differenced against the pose predicted for the sample before it.
    if (!have_previous_) return;
    Eigen::Matrix<double, 5, 1> next;
    step(state_, last_applied, next, nullptr, nullptr);
    if (!next.allFinite()) return;
    state_ = next;
    previous_pose_ = state_.head<3>();
    return;
  }
  const double ts = settings_.sample_time_s;
  const plant::Parameters& p = settings_.parameters;
  if (have_previous_) {
    const Eigen::Vector2d a = accelerations(p, last_applied);
    const double a_v = a.x(), a_w = a.y();
    const double dtheta = measured.z() - previous_pose_.z();
    // theta(s) = theta0 + w0 s + a_w s^2 / 2 is known from the heading change; the chord is then
    // linear in v0: chord = v0 c + a_v m1 with c = int (cos, sin) theta(s) ds and
    // m1 = int s (cos, sin) theta(s) ds over the sample (the plant's quadrature).
    const double w0 = dtheta / ts - 0.5 * a_w * ts;
    Eigen::Vector2d c = Eigen::Vector2d::Zero(), m1 = Eigen::Vector2d::Zero();
    for_each_node(settings_.panels, ts, [&](double s, double w) {
      const double th = previous_pose_.z() + w0 * s + 0.5 * a_w * s * s;
      const Eigen::Vector2d direction(std::cos(th), std::sin(th));
      c += w * direction;
      m1 += w * s * direction;
    });
    const Eigen::Vector2d chord = measured.head<2>() - previous_pose_.head<2>();
    const double c2 = c.squaredNorm();
    if (c2 > 1e-12 * ts * ts) {
      const double v0 = c.dot(chord - a_v * m1) / c2;
      state_[3] = v0 + a_v * ts;
    }
    state_[4] = w0 + a_w * ts;
  }
  state_[0] = measured.x();
  state_[1] = measured.y();
  state_[2] = measured.z();
  previous_pose_ = measured;
  have_previous_ = true;
}

bool NominalPredictor::mean_velocity(const Eigen::Ref<const Eigen::VectorXd>& z,
                                     const Torques& last_tau, Eigen::Vector2d& velocity,
                                     Eigen::MatrixXd* d_velocity_d_state) const noexcept {
  velocity = z.segment<2>(3) -
             0.5 * settings_.sample_time_s * accelerations(settings_.parameters, last_tau);
  if (d_velocity_d_state) {
    d_velocity_d_state->setZero();
    (*d_velocity_d_state)(0, 3) = 1.0;
    (*d_velocity_d_state)(1, 4) = 1.0;
  }
  return true;
}

void NominalPredictor::current_state(Eigen::Ref<Eigen::VectorXd> z) const noexcept { z = state_; }

void NominalPredictor::step(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                            Eigen::Ref<Eigen::VectorXd> z_next, Eigen::MatrixXd* d_next_d_state,
                            Eigen::MatrixXd* d_next_d_tau) const noexcept {
  StateJacobian a;
  TorqueJacobian b;
  step_fixed(z, tau, z_next, d_next_d_state ? &a : nullptr, d_next_d_tau ? &b : nullptr);
  if (d_next_d_state) *d_next_d_state = a;
  if (d_next_d_tau) *d_next_d_tau = b;
}

void NominalPredictor::step_sensitivity(const Eigen::Ref<const Eigen::VectorXd>& z,
                                        const Torques& tau, Eigen::Ref<Eigen::VectorXd> z_next,
                                        const Eigen::Ref<const Eigen::MatrixXd>& d_state_d_u,
                                        Eigen::Ref<Eigen::MatrixXd> d_next_d_u,
                                        Eigen::MatrixXd* d_next_d_tau) const noexcept {
  StateJacobian a;
  TorqueJacobian b;
  step_fixed(z, tau, z_next, &a, d_next_d_tau ? &b : nullptr);
  d_next_d_u.noalias() = a.lazyProduct(d_state_d_u);
  if (d_next_d_tau) *d_next_d_tau = b;
}

bool NominalPredictor::step_adjoint(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                                    const Eigen::Ref<const Eigen::VectorXd>& w_next,
                                    Eigen::Ref<Eigen::VectorXd> w_state,
                                    Torques& w_tau) const noexcept {
  StateJacobian a;
  TorqueJacobian b;
  Eigen::Matrix<double, 5, 1> z_next;
  step_fixed(z, tau, z_next, &a, &b);
  w_state.noalias() = a.transpose() * w_next;
  w_tau.noalias() = b.transpose() * w_next;
  return true;
}

void NominalPredictor::step_fixed(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                                  Eigen::Ref<Eigen::VectorXd> z_next, StateJacobian* d_next_d_state,
                                  TorqueJacobian* d_next_d_tau) const noexcept {
  const plant::Parameters& p = settings_.parameters;
  const double ts = settings_.sample_time_s;
  const double gv = p.linear_gain();
  const double gw = p.angular_gain();
  const double theta0 = z[2], v0 = z[3], w0 = z[4];
  const Eigen::Vector2d a = accelerations(p, tau);
  const double a_v = a.x(), a_w = a.y();
  // x(ts) = x0 + int_0^ts v(s) cos(theta(s)) ds, v = v0 + a_v s, theta = theta0 + w0 s + a_w s^2/2.
  double x = z[0], y = z[1];
  // Partial derivatives of x, y with respect to (theta0, v0, w0, a_v, a_w).
  Eigen::Matrix<double, 2, 5> d = Eigen::Matrix<double, 2, 5>::Zero();
  const bool want = d_next_d_state != nullptr || d_next_d_tau != nullptr;
  for_each_node(settings_.panels, ts, [&](double s, double w) {
    const double v = v0 + a_v * s;
    const double th = theta0 + w0 * s + 0.5 * a_w * s * s;
    const double c = std::cos(th), sn = std::sin(th);
    x += w * v * c;
    y += w * v * sn;
    if (want) {
      // d/d theta0, d/d v0, d/d w0, d/d a_v, d/d a_w
      d(0, 0) += -w * v * sn;
      d(1, 0) += w * v * c;
      d(0, 1) += w * c;
      d(1, 1) += w * sn;
      d(0, 2) += -w * v * sn * s;
      d(1, 2) += w * v * c * s;
      d(0, 3) += w * c * s;
      d(1, 3) += w * sn * s;
      d(0, 4) += -w * v * sn * 0.5 * s * s;
      d(1, 4) += w * v * c * 0.5 * s * s;
    }
  });
  z_next[0] = x;
  z_next[1] = y;
  z_next[2] = theta0 + w0 * ts + 0.5 * a_w * ts * ts;
  z_next[3] = v0 + a_v * ts;
  z_next[4] = w0 + a_w * ts;
  if (d_next_d_state != nullptr) {
    auto& A = *d_next_d_state;
    A.setIdentity();
    A.block<2, 3>(0, 2) = d.leftCols<3>();
    A(2, 4) = ts;
    A(3, 3) = 1.0;
    A(4, 4) = 1.0;
  }
  if (d_next_d_tau != nullptr) {
    // a_v = gv (tau_R + tau_L), a_w = gw (tau_L - tau_R).
    auto& B = *d_next_d_tau;
    B.setZero();
    for (int row = 0; row < 2; ++row) {
      B(row, 0) = d(row, 3) * gv - d(row, 4) * gw;
      B(row, 1) = d(row, 3) * gv + d(row, 4) * gw;
    }
    B(2, 0) = -0.5 * gw * ts * ts;
    B(2, 1) = 0.5 * gw * ts * ts;
    B(3, 0) = gv * ts;
    B(3, 1) = gv * ts;
    B(4, 0) = -gw * ts;
    B(4, 1) = gw * ts;
  }
}

}  // namespace anpc::control
