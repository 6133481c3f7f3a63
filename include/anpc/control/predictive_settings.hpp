#pragma once
// The predictive controller's tuning (PredictiveSettings), its choice of optimiser and of the
// applied element, and what a step reports beyond its output (PredictiveDiagnostics): shared by
// PredictiveController, RealTimeIteration and the horizon problem they solve.

#include <cmath>
#include <optional>
#include <span>
#include <string_view>

#include "anpc/core/option.hpp"

namespace anpc::control {

/// GaussNewtonReusedHessian is Gauss-Newton that keeps the first iteration's J^T J for the
/// step's later iterations and takes their exact gradient by the predictor's adjoint (a backward
/// pass) instead of a new residual Jacobian (forward sensitivities in 2N directions); the minimum
/// is the same. A new J^T J is formed when its step fails or converges slowly. It needs
/// Predictor::step_adjoint; without it, it is GaussNewton (docs/performance.md compares the two).
/// RealTimeIteration is one Gauss-Newton step per sample on the shifted warm start, linearised at
/// the state predicted for the sample before its measurement arrives: the controller
/// control::RealTimeIteration (real_time_iteration.hpp) runs it, PredictiveController the others.
enum class Optimizer { Paper, Gradient, GaussNewton, GaussNewtonReusedHessian, RealTimeIteration };
/// "paper", "gradient", "gauss-newton", "gauss-newton-reused-hessian", "rti".
[[nodiscard]] std::string_view to_string(Optimizer o);
/// The optimiser to_string names `name`, or none.
[[nodiscard]] std::optional<Optimizer> optimizer_from_string(std::string_view name);

/// Which element of the optimised sequence is applied: the first (receding horizon, default) or
/// the last, the literal reading of eqs. 75-76.
enum class ApplyRule { First, Last };
/// "first", "last".
[[nodiscard]] std::string_view to_string(ApplyRule a);
[[nodiscard]] std::optional<ApplyRule> apply_rule_from_string(std::string_view s);

/// The controller's tuning. The defaults are the tuned preset's (recipe::tuned_controller, `anpc
/// track`'s default, docs/control.md) at the paper's sample time, 0.5 s (tests/recipe/
/// options_test.cpp holds them to it). The paper's own controller is recipe::paper_controller.
struct PredictiveSettings {
  int horizon = 5;  ///< N
  /// Samples predicted past the horizon with zero correction (tau = tau_ref), whose pose errors
  /// also count: they judge the velocity the horizon leaves the robot with. Not in the paper
  /// (0 is the paper's cost); docs/control.md measures it.
  int tail_steps = 2;
  /// The predictor's step Delta [s], a whole multiple m of the sample time Ts (0: Ts).
  /// With m > 1 the horizon is N steps of Delta, the reference is read every m samples, and the
  /// plan is re-solved every sample: its first step's torques are applied over one sample, and
  /// the warm start is the last plan moved on by 1/m of a step (linear between its steps). The
  /// predictor must give the present state at every sample (ident::PostureIdentifier::
  /// set_control_phases, a predictor at Delta); the EKF then runs on the nominal robot at the
  /// sample time and the predictor observes its pose. The feedforward applied over a sample is
  /// the line through its first two steps' torques at the sample's middle (a held step's torque
  /// would come (Delta - Ts) / 2 late). Not with RealTimeIteration.
  double prediction_step_s = 0.0;
  /// The step the weights below are given for [s] (0: whatever the prediction step is). At a
  /// prediction step Delta the weights on errors, effort, speeds and limits count Delta /
  /// weight_step_s of theirs per step and the rate weight weight_step_s / Delta, so that the cost
  /// is the same time integral at every step (a rate is a difference over Delta).
  double weight_step_s = 0.5;
  double q = 100.0;      ///< weight on ex^2 + ey^2 [1/m^2]
  double q_theta = 1.0;  ///< weight on etheta^2 [1/rad^2]
  double r = 0.1;        ///< weight on |tau'|^2 [1/(N m)^2]
  double r_rate = 1.0;   ///< weight on |tau(n) - tau(n-1)|^2 [1/(N m)^2]
  /// Weight on the speed error (v_r - v)^2 of each predicted sample [s^2/m^2]. The speed and limit
  /// terms are the exact-gradient optimisers'; Optimizer::Paper (eqs. 55-58) leaves them out.
  double q_v = 100.0;
  double q_omega = 0.0;  ///< weight on (omega_r - omega)^2 of each sample [s^2/rad^2]
  /// The speed weights hold in full over the start, until the robot first comes within
  /// start_radius_m of the reference (they keep the start smooth), and at this fraction of
  /// q_v and q_omega after it, so that they do not hold back the speed a robot that has fallen
  /// behind (a payload, a bump) needs to win the ground back (docs/control.md, "The speed
  /// weight after the start"). Optimizer::RealTimeIteration keeps them in full throughout: its one
  /// Gauss-Newton step a sample needs their damping; so does a controller behind a late pose
  /// (the context's estimator.delay_samples > 0), which plans from an extrapolated pose.
  double speed_weight_after_start = 0.1;
  double start_radius_m = 0.02;
  /// w_limit on each predicted sample's speed beyond the context's speed limits [s^2/m^2] (which
  /// limit_motion() makes hard on the applied torques): the plan keeps to them
  /// too, not only the applied torque (0: only the applied torque; docs/control.md measures both).
  double motion_limit_weight = 1e4;
  /// The predictor's adaptation is held (Predictor::hold_adaptation) over a sample whose
  /// torques were at the torque limits or changed by the speed limits (with
  /// adapt_hold_at_limits), and over the start's transient, until the robot first comes within
  /// adapt_hold_error_m of the reference: what the model learns there is the limits' and the
  /// transient's, not the plant's.
  bool adapt_hold_at_limits = true;
  double adapt_hold_error_m = 0.05;
  Optimizer optimizer = Optimizer::GaussNewton;
  ApplyRule apply = ApplyRule::First;
  int max_iterations = 20;           ///< not read by RealTimeIteration (one step per sample)
  double tolerance = 1e-9;           ///< stop when an iteration lowers J by less than this fraction
  double paper_learning_rate = 1.0;  ///< eta of eqs. 55-58
  double time_budget_us = 0.0;       ///< stop iterating after this long (0: no budget)
  bool warm_start = true;            ///< start from the last solution shifted by one sample
  /// Throws std::invalid_argument naming the setting: its row of predictive_options(), or
  /// horizon in [1, 50], tail_steps in [0, 50], prediction_step_s a whole multiple of the loop's
  /// `sample_time_s`, q + q_theta > 0.
  void validate(double sample_time_s) const;
  /// m, the control samples per prediction step at sample time `sample_time_s` (1 when
  /// prediction_step_s is 0).
  [[nodiscard]] int stride(double sample_time_s) const {
    return prediction_step_s > 0 ? static_cast<int>(std::lround(prediction_step_s / sample_time_s))
                                 : 1;
  }
  /// Delta, the prediction step: the sample time at m = 1, else prediction_step_s.
  [[nodiscard]] double step_s(double sample_time_s) const {
    return stride(sample_time_s) == 1 ? sample_time_s : prediction_step_s;
  }
};

/// The table of the settings that a scenario's `controller:` section sets as they are (its key,
/// flag, help, range and place): every setting but horizon, tail_steps and prediction_step_s,
/// which the section gives in its own terms (recipe/options.hpp: horizon 0 means horizon_s,
/// tail_s is in seconds, prediction_step_s 0 is the automatic step). validate() checks against it.
[[nodiscard]] std::span<const Option<PredictiveSettings>> predictive_options();

/// What the last step found, beyond ControlOutput.
struct PredictiveDiagnostics {
  double initial_cost = 0.0;
  double final_cost = 0.0;
  int accepted_iterations = 0;
  bool monotone = true;  ///< every accepted iteration lowered the cost
  bool stopped_on_budget = false;
};

}  // namespace anpc::control
