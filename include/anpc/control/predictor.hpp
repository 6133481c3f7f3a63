#pragma once
// What the predictive controller predicts through: a discrete-time model of the robot over one
// sample, z(k+1) = F(z(k), tau(k)), whose first three state entries are the pose
// (x, y, theta) with theta continuous (unwrapped). The neural posture identifier and the
// nominal physics model both implement it, so that model error and optimiser behaviour can be
// told apart.

#include <Eigen/Core>
#include <utility>

#include "anpc/core/types.hpp"

namespace anpc::control {

class Predictor {
 public:
  virtual ~Predictor() = default;

  /// Size of the state z (>= 3; the pose first).
  [[nodiscard]] virtual int state_size() const = 0;

  /// Starts over for a run that begins at `initial` at rest.
  virtual void reset(const Pose& initial) = 0;

  /// Called once per sample with the newest measured pose and the torques applied over the
  /// sample that just ended: updates the present state estimate and, if the model adapts
  /// online, its parameters. A non-finite measurement (a lost sample) advances the estimate by
  /// the model with `last_applied` instead, so that the next measurement is compared with the
  /// right sample. Allocation-free and exception-free.
  virtual void observe(const Pose& measured, const Torques& last_applied) noexcept = 0;
  /// While held, observe() learns nothing from its samples (the model steps on as without
  /// adaptation): the controller holds it over samples it knows are no fit to learn from (at the
  /// torque or speed limits, far off the reference). A model that does not adapt ignores it.
  virtual void hold_adaptation(bool /*hold*/) noexcept {}

  /// The present state z(k) (size state_size()).
  virtual void current_state(Eigen::Ref<Eigen::VectorXd> z) const noexcept = 0;

  /// z_next = F(z, tau). When given, `d_next_d_state` (n x n) and `d_next_d_tau` (n x 2) receive
  /// the Jacobians; they must already have those sizes. Allocation-free, exception-free.
  virtual void step(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                    Eigen::Ref<Eigen::VectorXd> z_next, Eigen::MatrixXd* d_next_d_state,
                    Eigen::MatrixXd* d_next_d_tau) const noexcept = 0;

  /// z_next = F(z, tau) with forward sensitivities, for the optimiser's horizon: given the
  /// derivatives `d_state_d_u` (n x m, any m >= 0) of z with respect to m parameters u,
  /// writes d_next_d_u = dF/dz d_state_d_u (n x m) without forming dF/dz, and, when given,
  /// `d_next_d_tau` = dF/dtau (n x 2, already that size). z_next is step()'s to the last bit.
  /// `d_next_d_u` must not alias `d_state_d_u`. Allocation-free, exception-free.
  virtual void step_sensitivity(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                                Eigen::Ref<Eigen::VectorXd> z_next,
                                const Eigen::Ref<const Eigen::MatrixXd>& d_state_d_u,
                                Eigen::Ref<Eigen::MatrixXd> d_next_d_u,
                                Eigen::MatrixXd* d_next_d_tau) const noexcept = 0;

  /// The adjoint of one step (a vector-Jacobian product), for the optimiser's exact gradient by
  /// a backward pass over the horizon: given weights w_next (n) on z_next = F(z, tau), writes
  /// w_state = (dF/dz)^T w_next (n) and w_tau = (dF/dtau)^T w_next, without forming dF/dz.
  /// Returns false if the predictor has no adjoint (this default); the controller then uses
  /// the forward sensitivities instead. `w_state` must not alias `w_next`. Allocation-free,
  /// exception-free.
  virtual bool step_adjoint(const Eigen::Ref<const Eigen::VectorXd>& /*z*/, const Torques& /*tau*/,
                            const Eigen::Ref<const Eigen::VectorXd>& /*w_next*/,
                            Eigen::Ref<Eigen::VectorXd> /*w_state*/,
                            Torques& /*w_tau*/) const noexcept {
    return false;
  }

  /// The entries of z that hold applied torques (the identifier's tau(k-1)), as (first, count):
  /// known inputs, not uncertain state, so an estimator's process noise does not reach them and
  /// no measurement corrects them. Default: none.
  [[nodiscard]] virtual std::pair<int, int> torque_entries() const { return {0, 0}; }

  /// What wheel encoders measure, as a function of the state: the mean velocity (v [m/s],
  /// omega [rad/s]) over the sample that ended in z, under the torques `last_tau` held over it.
  /// When given, `d_velocity_d_state` (2 x n, already that size) receives its Jacobian. Returns
  /// false if this predictor's state does not carry it (this default); an estimator then fuses
  /// the pose alone. Allocation-free, exception-free.
  virtual bool mean_velocity(const Eigen::Ref<const Eigen::VectorXd>& /*z*/,
                             const Torques& /*last_tau*/, Eigen::Vector2d& /*velocity*/,
                             Eigen::MatrixXd* /*d_velocity_d_state*/) const noexcept {
    return false;
  }
};

}  // namespace anpc::control
