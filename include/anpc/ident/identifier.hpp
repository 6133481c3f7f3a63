#pragma once
// The posture identifier as the controller's predictor (control::Predictor): the trained
// network in its form, its recurrent state, its step Jacobians and the online adaptation.
//
// State z: StateLayout (step.hpp). step(z, tau) runs one network step (eqs. 65, 67, 11, 12)
// and composes the pose (IdentifierStep); its Jacobians are analytic (the network's step
// Jacobians chained with the scaling and the composition).
//
// observe(q(k+1), tau(k)) is the series-parallel update: the network steps from the present
// state, then the pose (and the last increment) are replaced by the measurement. With adaptation
// on, it also takes one gradient step on the one-step error of that prediction (eq. 13 for one
// pattern, the paper's online training; the context is held, as in eqs. 14-22). Allocation-free
// and exception-free after construction.

#include <Eigen/Core>
#include <span>
#include <vector>

#include "anpc/control/predictor.hpp"
#include "anpc/core/option.hpp"
#include "anpc/ident/model.hpp"
#include "anpc/ident/step.hpp"

namespace anpc::ident {

/// Online adaptation, one update per observe from the newest measured pose (series-parallel).
///   Gradient: one gradient step on 1/2 |O - O*|^2 (scaled) w.r.t. every weight, the paper's
///             online training. Slow here: the loss is badly conditioned (the torque-sum input that
///             carries the mass is small next to the others), see docs/identification.md.
///   RecursiveLeastSquares (default): recursive least squares with forgetting on the output layer
///             (W, Wb, D), which enters the outputs linearly: the same one-step error, minimised
///             with its own curvature instead of a fixed step. The first layer is held.
struct AdaptationSettings {
  enum class Method { Gradient, RecursiveLeastSquares };
  bool enabled = false;  ///< adapt the weights online
  Method method = Method::RecursiveLeastSquares;
  double learning_rate = 0.02;  ///< Gradient: step on the scaled one-step loss
  double gradient_clip = 1.0;   ///< Gradient: norm limit of each step's gradient
  double forgetting = 0.98;     ///< RLS: weight of the past per sample, in (0, 1]
  /// RLS: P(0) = this * I, the trust in the offline weights (small: a sample moves them little).
  double initial_covariance = 0.1;
  double max_covariance_trace = 1e3;  ///< RLS: no forgetting above this (no wind-up)
  /// The gate, a dead zone (docs/study.md, "Gating the adaptation"): the one-step position
  /// error |(e_x, e_y)| of each sample, its mean square smoothed over gate_window samples; the
  /// weights are updated (and the RLS covariance forgets) only while its root exceeds the
  /// larger of dead_zone_m and position_noise_std_m. Both 0: every sample updates.
  double dead_zone_m = 0.0;
  /// The sensor's position noise (one standard deviation on x and y) [m]: errors the size of
  /// the noise are not the model's to learn. recipe::ControllerSpec::apply_scenario copies it
  /// from the scenario's sensor, as it does the estimator's.
  double position_noise_std_m = 0.0;
  /// Model steps (samples at one control phase), >= 1 (1: the present step alone).
  double gate_window = 5.0;
  /// Change detection (RLS; docs/study.md, "Relearning after a change"): when the gate has been
  /// open for this many model steps in a row, the model does not fit the plant, and the
  /// covariance is set to change_covariance * I, so that the weights relearn quickly; it forgets
  /// slowly from there. The detector re-arms when the gate closes. 0: no detection.
  double change_after_steps = 0.0;
  double change_covariance = 0.1;  ///< RLS: P after a detected change
  /// The zone the gate applies: the larger of dead_zone_m and position_noise_std_m [m].
  [[nodiscard]] double effective_dead_zone_m() const {
    return dead_zone_m > position_noise_std_m ? dead_zone_m : position_noise_std_m;
  }
  /// Throws std::invalid_argument naming the setting: its row of adaptation_options(), or one of
  /// the settings that are not scenario keys (learning_rate, gradient_clip, max_covariance_trace,
  /// position_noise_std_m, gate_window, change_after_steps).
  void validate() const;
};

/// The table of the adaptation's settings that a scenario's `controller:` section sets as they
/// are (`adapt`, `adapt_forgetting`, `adapt_initial_covariance`, `adapt_dead_zone_m`,
/// `adapt_change_covariance`): key, flag, help, range and place. validate() checks against it.
[[nodiscard]] std::span<const Option<AdaptationSettings>> adaptation_options();

class PostureIdentifier final : public control::Predictor {
 public:
  /// Throws std::invalid_argument when the model or the settings are unusable.
  explicit PostureIdentifier(IdentifierModel model, AdaptationSettings adaptation = {});

  [[nodiscard]] int state_size() const override { return static_cast<int>(layout().size); }
  void reset(const Pose& initial) override;
  void observe(const Pose& measured, const Torques& last_applied) noexcept override;
  void hold_adaptation(bool hold) noexcept override { held_ = hold; }
  void current_state(Eigen::Ref<Eigen::VectorXd> z) const noexcept override;
  void step(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
            Eigen::Ref<Eigen::VectorXd> z_next, Eigen::MatrixXd* d_next_d_state,
            Eigen::MatrixXd* d_next_d_tau) const noexcept override;
  /// The network's tangent step: the directions go through the first layer, the slopes, the
  /// output layer and the pose composition (no n x n Jacobian is formed).
  void step_sensitivity(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                        Eigen::Ref<Eigen::VectorXd> z_next,
                        const Eigen::Ref<const Eigen::MatrixXd>& d_state_d_u,
                        Eigen::Ref<Eigen::MatrixXd> d_next_d_u,
                        Eigen::MatrixXd* d_next_d_tau) const noexcept override;
  /// The transpose of step_sensitivity's chain, layer by layer (about 3 x 135 multiply-adds for
  /// the default network, one direction's worth of work, and one forward step).
  bool step_adjoint(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                    const Eigen::Ref<const Eigen::VectorXd>& w_next,
                    Eigen::Ref<Eigen::VectorXd> w_state, Torques& w_tau) const noexcept override;

  /// Increment form in arc coordinates: o(k-1) / Ts, the arc length and heading change of the
  /// last sample over its duration (the mean v and omega on an arc of constant curvature). Other
  /// forms return false.
  bool mean_velocity(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& last_tau,
                     Eigen::Vector2d& velocity,
                     Eigen::MatrixXd* d_velocity_d_state) const noexcept override;

  /// tau(k-1), ..., tau(k-H) in the increment form; none in the paper form.
  [[nodiscard]] std::pair<int, int> torque_entries() const override {
    return layout().has_increment() ? std::pair{static_cast<int>(layout().previous_torque),
                                                static_cast<int>(2 * layout().torque_history)}
                                    : std::pair{0, 0};
  }

  /// Control samples per model step, m >= 1 (1: the controller samples at the model's step).
  /// With m > 1 the controller samples m times per model step (Ts = step / m) and observe()
  /// keeps m series-parallel states, one per phase of the control sample within the step: at
  /// sample k, phase k mod m is stepped over one model step from its pose m samples back with
  /// the mean of the m torques applied since, then corrected by the measurement; it is the
  /// present state, whose increment and torque entries cover the last model step as the model
  /// expects. Adaptation learns on phase 0 only (once per model step, the gate's window counted
  /// in model steps), and only from steps whose torques were held: each wheel's spread over the
  /// step within a tenth of the model's torque input scale (the patterns it was trained on).
  /// Allocates: call it before the run (it resets the phases).
  void set_control_phases(int phases);
  [[nodiscard]] int control_phases() const { return phases_; }

  [[nodiscard]] const StateLayout& layout() const { return step_.layout(); }
  /// First index of o(k-1) in z (increment form; -1 in the paper form).
  [[nodiscard]] int increment_offset() const { return static_cast<int>(layout().increment); }

  [[nodiscard]] const IdentifierModel& model() const { return step_.model(); }
  [[nodiscard]] const AdaptationSettings& adaptation() const { return adaptation_; }
  /// Throws std::invalid_argument on bad settings.
  void set_adaptation(const AdaptationSettings& adaptation);
  /// The one-step prediction q_m(k+1) made by the last observe, before the measurement replaced
  /// it, and its squared error |q_m - q|^2 (theta wrapped).
  [[nodiscard]] const Pose& last_prediction() const { return last_prediction_; }
  [[nodiscard]] double last_prediction_error() const { return last_error_; }
  /// Ok, or InvalidInput when the last observe got a non-finite measurement or torque (the
  /// state was kept), or NonFinite when the network produced one (the measurement was taken).
  [[nodiscard]] Status last_status() const { return status_; }
  /// The gate's smoothed one-step position error [m] after the last observe, and the samples
  /// since reset whose observe updated the weights.
  [[nodiscard]] double gate_error_m() const;
  [[nodiscard]] long adaptation_updates() const { return adaptation_updates_; }
  /// How many times the change detector fired since reset (AdaptationSettings::change_after_steps).
  [[nodiscard]] long changes_detected() const { return changes_detected_; }

 private:
  // The series-parallel update of z_ from the measurement after `tau` over one model step;
  // adapts (when on) only if `may_adapt`.
  void observe_step(const Pose& measured, const Torques& tau, bool may_adapt) noexcept;
  // Updates the gate's statistic with the last one-step error; whether to adapt on it.
  bool gate_open(const Pose& error) noexcept;
  // The change detector on the gate's state this step (AdaptationSettings::change_after_steps).
  void detect_change(bool gate_open) noexcept;
  void adapt(const Eigen::Vector3d& target_raw) noexcept;
  void adapt_recursive_least_squares(const Eigen::Vector3d& target_raw) noexcept;

  IdentifierStep step_;  // the model and the step's workspace
  AdaptationSettings adaptation_;
  Eigen::VectorXd z_;  // present state
  Pose last_prediction_ = Pose::Zero();
  double last_error_ = 0.0;
  Status status_ = Status::Ok;
  double gate_mean_square_ = 0.0;  // the smoothed |(e_x, e_y)|^2 [m^2]
  long gate_open_steps_ = 0;       // model steps in a row with the gate open
  long changes_detected_ = 0;
  // The measured steps in a row since the last lost sample: after one, the state a step starts
  // from is the model's own prediction (its pose, then the increment and the context it carries
  // on), and a step from it is not the plant's to learn. Two measured steps clear both; under
  // 30 % dropout one leaves the adaptation 1.7x worse than the offline weights, two level
  // (docs/study.md, "What the adaptation learns from").
  static constexpr long kMeasuredBeforeLearning = 2;
  long measured_steps_ = kMeasuredBeforeLearning;
  bool held_ = false;  // hold_adaptation
  long adaptation_updates_ = 0;
  // The control phases (set_control_phases): each phase's state and the last m torques.
  int phases_ = 1;
  long observed_ = 0;  // observe calls since reset
  std::vector<Eigen::VectorXd> phase_states_;
  std::vector<Torques> torque_ring_;

  // Workspace of observe and the adaptation.
  Eigen::VectorXd z_next_, gradient_, d_input_, d_context_, zero_context_, d_output_;
  Eigen::MatrixXd covariance_;  // RLS P over the regressor (h, 1, G) [f x f]
  Eigen::VectorXd regressor_, gain_, covariance_regressor_;
};

}  // namespace anpc::ident
