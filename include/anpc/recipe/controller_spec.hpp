#pragma once
// Which controller a run uses, with every setting it takes, and the named presets: the tuned
// recipe (docs/control.md says how it was chosen) and the paper's own controller. Plain data; the
// CLI reads it from a scenario's `controller:` section and its flags (recipe/options.hpp has the
// table of keys), and recipe/run.hpp builds and runs it.

#include <optional>
#include <string_view>

#include "anpc/control/baselines/kanayama.hpp"
#include "anpc/control/baselines/linear_mpc.hpp"
#include "anpc/control/motion_limits.hpp"
#include "anpc/control/predictive_settings.hpp"
#include "anpc/ident/identifier.hpp"
#include "anpc/sim/scenario.hpp"

namespace anpc::recipe {

enum class ControllerKind { Anpc, Kanayama, LinearMpc };
enum class PredictorKind { Neural, Nominal };
enum class FeedforwardKind { Neural, ModelInverse, None };

/// "anpc", "kanayama", "linear-mpc".
[[nodiscard]] std::string_view to_string(ControllerKind k);
[[nodiscard]] std::optional<ControllerKind> controller_kind_from_string(std::string_view s);
/// "neural", "nominal".
[[nodiscard]] std::string_view to_string(PredictorKind k);
[[nodiscard]] std::optional<PredictorKind> predictor_kind_from_string(std::string_view s);
/// "neural", "model-inverse", "none".
[[nodiscard]] std::string_view to_string(FeedforwardKind k);
[[nodiscard]] std::optional<FeedforwardKind> feedforward_kind_from_string(std::string_view s);

/// A default ControllerSpec is the tuned preset (tuned_controller()).
struct ControllerSpec {
  ControllerKind kind = ControllerKind::Anpc;
  PredictorKind predictor = PredictorKind::Neural;
  FeedforwardKind feedforward = FeedforwardKind::Neural;
  /// Online adaptation of the neural identifier: whether and how it adapts. On, behind its dead
  /// zone: 3 mm, about twice the one-step error the paper's disturbance leaves the trained
  /// identifier (docs/study.md, "Gating the adaptation").
  ident::AdaptationSettings adaptation{.enabled = true, .dead_zone_m = 0.003};
  bool adapt_feedforward = false;  ///< online adaptation of the neural feedforward
  /// anpc's settings: control::PredictiveSettings' defaults with the horizon in time. Its
  /// horizon 0 means horizon_s; its prediction_step_s 0 means the auto step
  /// (auto_prediction_step); apply_scenario resolves both, and tail_s, for the scenario.
  control::PredictiveSettings anpc = [] {
    control::PredictiveSettings a;
    a.horizon = 0;
    return a;
  }();
  /// The horizon [s] when anpc.horizon is 0: N = horizon_s / Delta steps, rounded, in [1, 50].
  double horizon_s = 2.5;
  /// The samples judged past the horizon with tau' = 0, in seconds: tail_s / Delta steps.
  double tail_s = 1.0;
  /// The adaptation gate's window [s]: adaptation.gate_window = this / Delta steps, at least 1.
  double adapt_gate_window_s = 2.5;
  /// The change detector's time [s]: adaptation.change_after_steps = this / Delta steps (0: no
  /// detection).
  double adapt_change_after_s = 0.0;
  /// Lengthen anpc's horizon to horizon_covering_limits() when that is longer: a robot whose
  /// torques are limited needs longer to correct an error, and a horizon shorter than that sees
  /// no way to.
  bool horizon_to_limits = true;
  control::KanayamaSettings kanayama;
  control::LinearMpcSettings linear_mpc;
  /// What the user says the robot is (the scenario's `controller.nominal_model`); unset: the
  /// scenario's nominal model (sim::nominal_model: the catalogue robot, or a MuJoCo robot file's
  /// figures). Never the simulated plant's parameters, its drivetrain or its events.
  std::optional<plant::Parameters> nominal_model;
  /// What every controller is given (control/context.hpp). Its speed limits are the user's
  /// (the `controller:` keys max_speed_mps, max_reverse_speed_mps, max_angular_speed_radps);
  /// apply_scenario sets the rest from the scenario: the sample time, the torque limits, the
  /// estimator, and the nominal model (nominal_model, else the scenario's), which is what the
  /// model-based parts believe the robot is (the nominal predictor, the model-inverse
  /// feedforward, the baselines and every state estimator).
  control::ControlContext context;

  /// Sets the context from the scenario and resolves the settings given in time for its
  /// prediction step (horizon_s, tail_s, the adaptation's windows); with horizon_to_limits,
  /// lengthens anpc's horizon to cover the limits.
  void apply_scenario(const sim::Scenario& s);
};

/// The prediction step the recipe picks for sample time `ts_s` when none is set: the whole
/// multiple of ts_s nearest kAutoPredictionStep_s, at least ts_s (so ts_s itself at and above
/// it); the nominal predictor, whose state is physical, at every rate (docs/control.md).
inline constexpr double kAutoPredictionStep_s = 0.2;
[[nodiscard]] double auto_prediction_step(double ts_s, PredictorKind predictor);

/// The time a robot of model `nominal` needs at its torque limits, from rest, to turn by 45
/// degrees (full torque difference, then full reverse: 2 sqrt((pi/4) / alpha_max)) or to reach
/// the speed limit and stop again (2 v_max / a_max), whichever is longer; 0 without limits.
[[nodiscard]] double settling_time_at_limits(const plant::Parameters& nominal,
                                             const plant::TorqueLimits& limits,
                                             const control::MotionLimits& motion);
/// The horizon [steps of ts_s] that covers settling_time_at_limits, at most 50.
[[nodiscard]] int horizon_covering_limits(const plant::Parameters& nominal,
                                          const plant::TorqueLimits& limits,
                                          const control::MotionLimits& motion, double ts_s);

/// The tuned controller (a default ControllerSpec), `anpc track`'s default: from the sweep of
/// docs/control.md, smooth (no reversals, no ripple between samples) on both of the paper's cases
/// at N = 1 and N = 5 and below the paper's MSE in all twelve figures; the speed-error weight q_v
/// and the speed limits of control::MotionLimits' defaults give a start without a reversal from 0.5
/// m / 45 degrees off (docs/control.md, "A start a robot can take").
[[nodiscard]] ControllerSpec tuned_controller();

/// The paper's controller as section III.C writes it: the cost of eq. 52 without the rate,
/// speed and limit terms, no tail, the gradient descent of eqs. 55-58, no speed limits.
[[nodiscard]] ControllerSpec paper_controller();

}  // namespace anpc::recipe
