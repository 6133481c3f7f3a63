#pragma once
// The predictive controller's steps, for the tests (and benchmarks) that check or time each one:
// a friend of PredictiveController, so that the steps stay out of its public interface.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <vector>

#include "anpc/control/predictive_controller.hpp"

namespace anpc::control {

struct PredictiveControllerTestAccess {
  using Controller = PredictiveController;

  /// Estimates the present state from the input's measurement and sets up tau_ref and the
  /// reference for the horizon: the first part of step().
  static void prepare(Controller& c, const ControlInput& input) {
    ControlOutput unused;
    ControlInput seen;
    c.diagnostics_ = {};
    (void)c.estimate_and_set_up(input, unused, seen);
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

  // What prepare() set up for the step's optimisation, for the benchmarks that solve the same
  // problem with another solver (bench/peers/): the present state, the feedforward torques and
  // the reference over the N + tail samples, the reference's speeds, the branch of the
  // orientation error, the torques applied over the last sample, and the bounds on u.
  static const Eigen::VectorXd& present_state(const Controller& c) { return c.z0_; }
  static const std::vector<Torques>& reference_torques(const Controller& c) { return c.tau_ref_; }
  static const std::vector<Pose>& reference(const Controller& c) { return c.reference_; }
  static const std::vector<Eigen::Vector2d>& reference_speed(const Controller& c) {
    return c.reference_speed_;
  }
  static double theta_branch(const Controller& c) { return c.theta_branch_; }
  static const Torques& last_applied(const Controller& c) { return c.last_applied_; }
  static const Eigen::VectorXd& lower_bounds(const Controller& c) { return c.lower_; }
  static const Eigen::VectorXd& upper_bounds(const Controller& c) { return c.upper_; }
  /// Which of the speed rows (v, omega) and limit rows (v, omega) the cost has.
  static std::array<bool, 2> speed_rows(const Controller& c) { return c.speed_row_; }
  static std::array<bool, 2> limit_rows(const Controller& c) { return c.limit_row_; }
  static int residual_count(const Controller& c) { return c.nr_; }

  /// The rest of step() after an optimisation that found `u` at cost `cost` in `iterations`
  /// (another solver's): u becomes the controller's plan (the next warm start), and the output,
  /// the speed limits and the feedforward's adaptation follow as in step() (valid input only).
  static Status finish_step(Controller& c, const ControlInput& input, const Eigen::VectorXd& u,
                            double cost, int iterations, ControlOutput& output) {
    c.u_ = u;
    c.have_previous_ = true;
    c.diagnostics_ = {};
    c.diagnostics_.final_cost = cost;
    output = ControlOutput{};
    const bool filtered = c.context_.estimator.kind != estimation::EstimatorKind::None;
    ControlInput estimated = input;
    estimated.measured_pose = c.estimator_.pose();
    return c.finish_step(filtered ? estimated : input, iterations, output);
  }
};

}  // namespace anpc::control
