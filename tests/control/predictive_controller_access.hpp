#pragma once
// The predictive controller's steps, for the tests (and benchmarks) that check or time each one:
// a friend of PredictiveController, so that the steps stay out of its public interface.

#include <Eigen/Core>

#include "anpc/control/predictive_controller.hpp"

namespace anpc::control {

struct PredictiveControllerTestAccess {
  using Controller = PredictiveController;

  /// Estimates the present state from the input's measurement and sets up tau_ref and the
  /// reference for the horizon: the first part of step().
  static void prepare(Controller& c, const ControlInput& input) {
    (void)c.estimator_.update(input.measurement(), input.last_applied);
    ControlInput estimated = input;
    estimated.measured_pose = c.estimator_.pose();
    c.set_up_horizon(c.settings_.estimator.kind == estimation::EstimatorKind::None ? input
                                                                                   : estimated);
  }
  /// Predicts the horizon for corrections u and returns J1; with `with_jacobian`, also the
  /// residual Jacobian and the one-step torque Jacobians along the prediction.
  static double predict_horizon(Controller& c, const Eigen::VectorXd& u, bool with_jacobian) {
    return c.predict(u,
                     with_jacobian ? Controller::Derivatives::Full : Controller::Derivatives::None);
  }
  static void horizon_gradient(const Controller& c, Eigen::VectorXd& gradient) {
    c.horizon_gradient(gradient);
  }
  static bool adjoint_gradient(Controller& c, const Eigen::VectorXd& u, Eigen::VectorXd& gradient) {
    return c.adjoint_gradient(u, gradient);
  }
  static void paper_gradient(const Controller& c, const Eigen::VectorXd& u,
                             Eigen::VectorXd& gradient) {
    c.paper_gradient(u, gradient);
  }
  /// The corrections u of the last optimisation (or of prepare's warm start).
  static const Eigen::VectorXd& corrections(const Controller& c) { return c.u_; }
  static const Eigen::MatrixXd& residual_jacobian(const Controller& c) { return c.jacobian_; }
  static const Eigen::VectorXd& residuals(const Controller& c) { return c.residuals_; }
  /// One-step torque Jacobian dq(t+n+1)/dtau(t+n) (3 x 2) along the last prediction.
  static Eigen::Matrix<double, 3, 2> one_step_jacobian(const Controller& c, int n) {
    return c.b_[static_cast<std::size_t>(n)].topRows<3>();
  }
  /// Predicted pose n = 1 .. N + tail of the last prediction (0: the present one).
  static Pose predicted_pose(const Controller& c, int n) { return c.states_.col(n).head<3>(); }
};

}  // namespace anpc::control
