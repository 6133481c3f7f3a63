#pragma once
// The nominal physics model as a predictor: the paper's plant (eqs. 4, 8, 9) with known
// parameters and no disturbance. With it the predictive controller is a plain nonlinear MPC,
// and its results show how much the learned identifier costs.

#include "anpc/control/predictor.hpp"
#include "anpc/plant/robot.hpp"

namespace anpc::control {

class NominalPredictor final : public Predictor {
 public:
  struct Settings {
    plant::Parameters parameters;  ///< what the model believes the robot is
    double sample_time_s = 0.5;
    int panels = 2;  ///< Gauss-Legendre panels per sample for x, y
  };

  explicit NominalPredictor(Settings settings);

  /// z = (x, y, theta, v, omega).
  [[nodiscard]] int state_size() const override { return 5; }
  void reset(const Pose& initial) override;
  /// Estimates v and omega from the last two measured poses and the torques applied in between:
  /// the heading change gives omega, and with it the heading over the sample; the chord is then
  /// linear in v (exact for the noise-free nominal plant, to the quadrature's accuracy). A
  /// non-finite measurement advances the estimate by the model instead.
  void observe(const Pose& measured, const Torques& last_applied) noexcept override;
  void current_state(Eigen::Ref<Eigen::VectorXd> z) const noexcept override;
  void step(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
            Eigen::Ref<Eigen::VectorXd> z_next, Eigen::MatrixXd* d_next_d_state,
            Eigen::MatrixXd* d_next_d_tau) const noexcept override;
  void step_sensitivity(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                        Eigen::Ref<Eigen::VectorXd> z_next,
                        const Eigen::Ref<const Eigen::MatrixXd>& d_state_d_u,
                        Eigen::Ref<Eigen::MatrixXd> d_next_d_u,
                        Eigen::MatrixXd* d_next_d_tau) const noexcept override;
  /// Through the step's 5 x 5 and 5 x 2 Jacobians (the state is small).
  bool step_adjoint(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                    const Eigen::Ref<const Eigen::VectorXd>& w_next,
                    Eigen::Ref<Eigen::VectorXd> w_state, Torques& w_tau) const noexcept override;

  /// (v, omega) at the end of the sample less half the sample's acceleration under `last_tau`:
  /// the mean over the sample, exact for the undisturbed model.
  bool mean_velocity(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& last_tau,
                     Eigen::Vector2d& velocity,
                     Eigen::MatrixXd* d_velocity_d_state) const noexcept override;

  [[nodiscard]] const Settings& settings() const { return settings_; }

 private:
  using StateJacobian = Eigen::Matrix<double, 5, 5>;
  using TorqueJacobian = Eigen::Matrix<double, 5, 2>;
  /// step() with fixed-size Jacobians.
  void step_fixed(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                  Eigen::Ref<Eigen::VectorXd> z_next, StateJacobian* d_next_d_state,
                  TorqueJacobian* d_next_d_tau) const noexcept;

  Settings settings_;
  Eigen::Matrix<double, 5, 1> state_ = Eigen::Matrix<double, 5, 1>::Zero();
  Pose previous_pose_ = Pose::Zero();
  bool have_previous_ = false;
};

}  // namespace anpc::control
