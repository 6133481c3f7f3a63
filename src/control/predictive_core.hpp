#pragma once
// What PredictiveController and RealTimeIteration share (internal to the library): the context
// and settings, the estimate of the present state, the horizon problem set up from it, the plan
// (the corrections u, moved on by a sample as the warm start, or held over an unusable sample),
// and the end of a step (the status, the output, the speed limits, the feedforward's and the
// predictor's adaptation).

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "anpc/control/context.hpp"
#include "anpc/control/controller.hpp"
#include "anpc/control/feedforward.hpp"
#include "anpc/control/horizon_problem.hpp"
#include "anpc/control/predictive_settings.hpp"
#include "anpc/control/predictor.hpp"
#include "anpc/estimation/state_estimator.hpp"

namespace anpc::control::detail {

struct PredictiveCore {
  /// Throws std::invalid_argument on a bad context or settings.
  PredictiveCore(const ControlContext& context, const PredictiveSettings& settings,
                 Predictor& predictor, Feedforward& feedforward);

  void reset(const Pose& initial_pose);
  /// Samples predicted: N + tail_steps.
  [[nodiscard]] int prediction_steps() const { return settings_.horizon + settings_.tail_steps; }
  /// The reference window's length past the present sample: (N + tail + 1) m.
  [[nodiscard]] int horizon() const { return (prediction_steps() + 1) * stride_; }

  /// The estimate from the input's measurement. False on an unusable input, with `output` then
  /// filled (hold_last_plan; the plan shifted first when `shift_plan`) and InvalidInput.
  bool estimate_present_state(const ControlInput& input, ControlOutput& output,
                              bool shift_plan) noexcept;
  /// The estimate, then the horizon set up from it. `seen` is the input the feedforward sees (its
  /// pose the estimate's when there is a filter). False as estimate_present_state is.
  bool estimate_and_set_up(const ControlInput& input, ControlOutput& output,
                           ControlInput& seen) noexcept;
  /// The horizon problem at present state `z0` for `input`'s window, and the warm start: the last
  /// plan moved on by a sample, projected on the bounds.
  void set_up_horizon(const ControlInput& input, const Eigen::VectorXd& z0) noexcept;
  /// The input with the estimated pose when there is a filter: what the feedforward sees.
  [[nodiscard]] ControlInput seen(const ControlInput& input) const noexcept;
  /// The rest of a step after the optimisation that took `iterations`: the status, the output,
  /// the speed limits and the feedforward's adaptation (which sees `seen`).
  Status finish_step(const ControlInput& seen, int iterations, ControlOutput& output) noexcept;
  /// Moves the plan (u_ and, with `reference_too`, the problem's tau_ref) on by one sample: one
  /// step at m = 1, 1/m of a step between its steps otherwise; the last step is held (u_: zero at
  /// m = 1).
  void shift_plan(bool reference_too) noexcept;
  /// On an unusable input: the last plan's next sample, or zero once the plan is used up. The
  /// plan is shifted by one sample first when `shift`.
  void hold_last_plan(ControlOutput& output, bool shift) noexcept;
  /// The present state the horizon starts from: the estimator's, or present_.
  [[nodiscard]] const Eigen::VectorXd& present_state() const;
  /// `input` with the reference every m samples (coarse_window_, filled by set_up_horizon).
  [[nodiscard]] ControlInput coarse(const ControlInput& input) const noexcept;
  /// The velocity (v, omega) at the present sample, from the estimate.
  [[nodiscard]] Eigen::Vector2d present_velocity() const;
  /// Passes output.tau through control::limit_motion (the hard speed limits).
  void limit_motion(ControlOutput& output) const noexcept;

  ControlContext context_;
  PredictiveSettings settings_;
  Predictor& predictor_;
  Feedforward& feedforward_;
  int stride_ = 1;                         // m
  double step_s_ = 0.0;                    // Delta
  double speed_weight_after_start_ = 1.0;  // the speed weights' scale once the start is over
  /// The EKF's model at m > 1: the nominal robot at the sample time.
  std::unique_ptr<Predictor> sample_predictor_;
  estimation::StateEstimator estimator_;
  Eigen::VectorXd present_;          // at m > 1 with the EKF: the predictor's state after its pose
  std::vector<Pose> coarse_window_;  // the reference every m samples: N + tail + 2 poses
  HorizonProblem problem_;
  Eigen::VectorXd u_;  // the plan: 2N corrections
  Torques last_applied_ = Torques::Zero();
  Pose present_pose_ = Pose::Zero(), previous_pose_ = Pose::Zero();  // estimated, at k and k - 1
  bool pose_gap_ = false;  // a sample was unusable since present_pose_
  bool have_previous_ = false;
  int missed_samples_ = 0;          // consecutive unusable inputs
  bool hold_adaptation_ = true;     // over the sample the last step's torques drive (reset: true)
  bool reached_reference_ = false;  // within adapt_hold_error_m of it once since reset
  bool start_over_ = false;         // within start_radius_m of it once since reset
  PredictiveDiagnostics diagnostics_;
};

}  // namespace anpc::control::detail
