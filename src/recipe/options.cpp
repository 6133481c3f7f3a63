#include "anpc/recipe/options.hpp"

#include <array>
#include <limits>

#include "option_builders.hpp"

namespace anpc::recipe {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kBig = kUnbounded;  // "any non-negative weight"

using detail::boolean;
using detail::choice;
using detail::integer;
using detail::number;
using detail::numbers;

using C = ControllerSpec;
// Each choice's names are its enum's own to_string, so that a name is written once.
const std::array kKinds{to_string(ControllerKind::Anpc), to_string(ControllerKind::Kanayama),
                        to_string(ControllerKind::LinearMpc)};
const std::array kPredictors{to_string(PredictorKind::Neural), to_string(PredictorKind::Nominal)};
const std::array kFeedforwards{to_string(FeedforwardKind::Neural),
                               to_string(FeedforwardKind::ModelInverse),
                               to_string(FeedforwardKind::None)};
const std::array kOptimizers{control::to_string(control::Optimizer::Paper),
                             control::to_string(control::Optimizer::Gradient),
                             control::to_string(control::Optimizer::GaussNewton),
                             control::to_string(control::Optimizer::GaussNewtonReusedHessian),
                             control::to_string(control::Optimizer::RealTimeIteration)};
const std::array kApplyRules{control::to_string(control::ApplyRule::First),
                             control::to_string(control::ApplyRule::Last)};
const std::array kMpcModels{control::to_string(control::MpcModel::Kinematic),
                            control::to_string(control::MpcModel::VelocityAugmented)};
const std::array kControllerOptions{
    choice<C>(
        "kind", "--controller", "controller: anpc (default), kanayama or linear-mpc", kKinds,
        [](const C& s) { return to_string(s.kind); },
        [](C& s, std::string_view n) { s.kind = *controller_kind_from_string(n); }),
    choice<C>(
        "predictor", "--predictor",
        "anpc's predictor: neural (the identifier) or nominal (the physics)", kPredictors,
        [](const C& s) { return to_string(s.predictor); },
        [](C& s, std::string_view n) { s.predictor = *predictor_kind_from_string(n); }),
    choice<C>(
        "feedforward", "--feedforward",
        "anpc's feedforward: neural (trained through the identifier), model-inverse or none",
        kFeedforwards, [](const C& s) { return to_string(s.feedforward); },
        [](C& s, std::string_view n) { s.feedforward = *feedforward_kind_from_string(n); }),
    integer<C>("horizon", "--horizon,-N",
               "prediction horizon N of the anpc controller [steps]; 0: horizon_s", 0, 50,
               [](C& s) -> int& { return s.anpc.horizon; }),
    number<C>(
        "horizon_s", "--horizon-s",
        "the anpc horizon in time when horizon is 0 [s]: N = horizon_s / prediction step", 0.0,
        kBig, [](C& s) -> double& { return s.horizon_s; }, true),
    number<C>("prediction_step_s", "--prediction-step",
              "the step anpc predicts and its networks learn at, a whole multiple of the sample "
              "time [s]; 0: the multiple nearest 0.2 s (the sample time above it)",
              0.0, kBig, [](C& s) -> double& { return s.anpc.prediction_step_s; }),
    boolean<C>("horizon_to_limits", "--horizon-to-limits",
               "lengthen the horizon to the time the robot needs at its torque limits to turn "
               "by 45 degrees (true/false; docs/control.md)",
               [](C& s) -> bool& { return s.horizon_to_limits; }),
    number<C>("weight_step_s", "--weight-step",
              "the step anpc's weights are given for [s]: at another prediction step they are "
              "scaled so that the cost is the same time integral; 0: per prediction step",
              0.0, kBig, [](C& s) -> double& { return s.anpc.weight_step_s; }),
    number<C>("tail_s", "--tail", "time judged past the horizon with tau' = 0 [s]", 0.0, kBig,
              [](C& s) -> double& { return s.tail_s; }),
    choice<C>(
        "optimizer", "--optimizer",
        "anpc's optimiser: paper, gradient, gauss-newton, gauss-newton-reused-hessian or rti "
        "(one Gauss-Newton step per sample, real-time iteration)",
        kOptimizers, [](const C& s) { return control::to_string(s.anpc.optimizer); },
        [](C& s, std::string_view n) { s.anpc.optimizer = *control::optimizer_from_string(n); }),
    number<C>("q", "--q", "weight Q on the position errors [1/m^2]", 0.0, kBig,
              [](C& s) -> double& { return s.anpc.q; }),
    number<C>("q_theta", "--q-theta", "weight on the orientation error [1/rad^2]", 0.0, kBig,
              [](C& s) -> double& { return s.anpc.q_theta; }),
    number<C>("r", "--r", "weight R on the feedback torques [1/(N m)^2]", 0.0, kBig,
              [](C& s) -> double& { return s.anpc.r; }),
    number<C>("r_rate", "--r-rate", "weight on the torque rate [1/(N m)^2] (not in the paper)", 0.0,
              kBig, [](C& s) -> double& { return s.anpc.r_rate; }),
    number<C>("q_v", "--q-v",
              "weight on each predicted sample's speed error (v_r - v)^2 [s^2/m^2] (not in the "
              "paper)",
              0.0, kBig, [](C& s) -> double& { return s.anpc.q_v; }),
    number<C>("q_omega", "--q-omega",
              "weight on each predicted sample's (omega_r - omega)^2 [s^2/rad^2] (not in the "
              "paper)",
              0.0, kBig, [](C& s) -> double& { return s.anpc.q_omega; }),
    number<C>(
        "max_speed_mps", "--max-speed",
        "speed limit |v| of every controller [m/s] (inf: none; default 0.5)", 0.0, kInf,
        [](C& s) -> double& { return s.context.motion.max_speed_mps; }, true),
    number<C>("max_reverse_speed_mps", "--max-reverse-speed",
              "reverse speed limit -v of every controller [m/s] (inf: none; default 0, forward "
              "only)",
              0.0, kInf, [](C& s) -> double& { return s.context.motion.max_reverse_speed_mps; }),
    number<C>(
        "max_angular_speed_radps", "--max-angular-speed",
        "angular speed limit |omega| of every controller [rad/s] (inf: none; default 2 pi, "
        "a turn a second)",
        0.0, kInf, [](C& s) -> double& { return s.context.motion.max_angular_speed_radps; }, true),
    number<C>("motion_limit_weight", "--motion-limit-weight",
              "anpc: weight on each predicted sample's speed beyond the limits [s^2/m^2] (0: only "
              "the applied torque keeps them)",
              0.0, kBig, [](C& s) -> double& { return s.anpc.motion_limit_weight; }),
    integer<C>("max_iterations", "--max-iterations", "optimiser iterations per step at most", 0,
               10000, [](C& s) -> int& { return s.anpc.max_iterations; }),
    number<C>("tolerance", "--tolerance",
              "stop when an iteration lowers J by less than this fraction", 0.0, 1.0,
              [](C& s) -> double& { return s.anpc.tolerance; }),
    number<C>("paper_learning_rate", "--paper-learning-rate",
              "the paper optimiser's step eta (eqs. 55-58)", 1e-12, kBig,
              [](C& s) -> double& { return s.anpc.paper_learning_rate; }),
    choice<C>(
        "apply", "--apply", "first (receding horizon) or last (literal eq. 75)", kApplyRules,
        [](const C& s) { return control::to_string(s.anpc.apply); },
        [](C& s, std::string_view n) { s.anpc.apply = *control::apply_rule_from_string(n); }),
    number<C>("time_budget_us", "--time-budget-us",
              "stop optimising after this long per step [us] (0: no budget)", 0.0, 1e9,
              [](C& s) -> double& { return s.anpc.time_budget_us; }),
    boolean<C>("warm_start", "--warm-start",
               "start from the last solution shifted by one sample (true/false)",
               [](C& s) -> bool& { return s.anpc.warm_start; }),
    boolean<C>(
        "adapt", "--adapt",
        "online adaptation of the neural identifier (true/false; default true, behind its dead "
        "zone)",
        [](C& s) -> bool& { return s.adaptation.enabled; }),
    number<C>("adapt_forgetting", "--adapt-forgetting",
              "forgetting factor of the identifier's recursive least squares, in (0, 1]", 1e-3, 1.0,
              [](C& s) -> double& { return s.adaptation.forgetting; }),
    number<C>("adapt_initial_covariance", "--adapt-p0",
              "initial covariance of the recursive least squares (trust in the offline weights: "
              "smaller is more trust)",
              1e-12, 1e6, [](C& s) -> double& { return s.adaptation.initial_covariance; }),
    number<C>("adapt_dead_zone_m", "--adapt-dead-zone",
              "adapt only while the identifier's smoothed one-step position error exceeds this "
              "and the sensor's position noise [m] (default 0.003; 0 and an ideal sensor: "
              "always adapt)",
              0.0, kBig, [](C& s) -> double& { return s.adaptation.dead_zone_m; }),
    number<C>("adapt_gate_window_s", "--adapt-gate-window",
              "the time the gate's one-step error is smoothed over [s] (at least one "
              "prediction step)",
              0.0, kBig, [](C& s) -> double& { return s.adapt_gate_window_s; }),
    number<C>("adapt_change_after_s", "--adapt-change-after",
              "a change is detected when the gate has been open this long [s]: the recursive "
              "least squares' covariance is then set to adapt_change_covariance, to relearn "
              "quickly (0: no detection)",
              0.0, kBig, [](C& s) -> double& { return s.adapt_change_after_s; }),
    number<C>("adapt_change_covariance", "--adapt-change-p",
              "the recursive least squares' covariance after a detected change", 1e-12, 1e6,
              [](C& s) -> double& { return s.adaptation.change_covariance; }),
    boolean<C>("adapt_hold_at_limits", "--adapt-hold-at-limits",
               "no adaptation from a sample whose torques were at the torque limits or changed "
               "by the speed limits (true/false)",
               [](C& s) -> bool& { return s.anpc.adapt_hold_at_limits; }),
    number<C>("adapt_hold_error_m", "--adapt-hold-error",
              "no adaptation over the start's transient, until the robot first comes within this "
              "of the reference [m] (.inf: no such hold)",
              0.0, std::numeric_limits<double>::infinity(),
              [](C& s) -> double& { return s.anpc.adapt_hold_error_m; }),
    boolean<C>("adapt_feedforward", "--adapt-feedforward",
               "online adaptation of the neural feedforward (true/false; default false)",
               [](C& s) -> bool& { return s.adapt_feedforward; }),
};

using K = control::KanayamaSettings;
const std::array kKanayamaOptions{
    number<K>(
        "k_x_per_s", {}, "gain k_x [1/s]", 0.0, kBig, [](K& s) -> double& { return s.k_x_per_s; },
        true),
    number<K>(
        "k_y_per_m2", {}, "gain k_y [1/m^2]", 0.0, kBig,
        [](K& s) -> double& { return s.k_y_per_m2; }, true),
    number<K>(
        "k_theta_per_m", {}, "gain k_theta [1/m]", 0.0, kBig,
        [](K& s) -> double& { return s.k_theta_per_m; }, true),
    number<K>("velocity_loop_gain", {}, "fraction of the deadbeat velocity loop, in (0, 1]", 1e-6,
              1.0, [](K& s) -> double& { return s.velocity_loop_gain; }),
};

using M = control::LinearMpcSettings;
const std::array kLinearMpcOptions{
    choice<M>(
        "model", {}, "kinematic or velocity-augmented", kMpcModels,
        [](const M& s) { return control::to_string(s.model); },
        [](M& s, std::string_view n) {
          const control::MpcModel model = *control::mpc_model_from_string(n);
          // The kinematic model's own defaults (docs/baselines.md) replace the augmented one's.
          if (model != s.model && model == control::MpcModel::Kinematic) s = M::kinematic();
          s.model = model;
        }),
    integer<M>("horizon", {}, "prediction steps N", 1, 100, [](M& s) -> int& { return s.horizon; }),
    numbers<M>("pose_weight", "Q on (e_x [m], e_y [m], e_theta [rad])", 3, 0.0, kBig,
               [](M& s) -> double* { return s.pose_weight.data(); }),
    numbers<M>("velocity_weight", "Q on (v_r - v [m/s], omega_r - omega [rad/s])", 2, 0.0, kBig,
               [](M& s) -> double* { return s.velocity_weight.data(); }),
    numbers<M>(
        "input_weight", "R on the two inputs, each > 0", 2, 0.0, kBig,
        [](M& s) -> double* { return s.input_weight.data(); }, true),
    number<M>("velocity_loop_gain", {}, "torque stage of the kinematic model, in (0, 1]", 1e-6, 1.0,
              [](M& s) -> double& { return s.velocity_loop_gain; }),
};

using P = plant::Parameters;
const std::array kNominalModelOptions{
    number<P>(
        "mass_kg", {}, "M the controllers assume [kg]", 0.0, kBig,
        [](P& s) -> double& { return s.mass_kg; }, true),
    number<P>(
        "inertia_kgm2", {}, "I the controllers assume [kg m^2]", 0.0, kBig,
        [](P& s) -> double& { return s.inertia_kgm2; }, true),
    number<P>(
        "axle_length_m", {}, "L the controllers assume [m]", 0.0, kBig,
        [](P& s) -> double& { return s.axle_length_m; }, true),
    number<P>(
        "wheel_radius_m", {}, "r the controllers assume [m]", 0.0, kBig,
        [](P& s) -> double& { return s.wheel_radius_m; }, true),
};
}  // namespace

std::span<const Option<ControllerSpec>> controller_options() { return kControllerOptions; }
std::span<const Option<control::KanayamaSettings>> kanayama_options() { return kKanayamaOptions; }
std::span<const Option<control::LinearMpcSettings>> linear_mpc_options() {
  return kLinearMpcOptions;
}
std::span<const Option<plant::Parameters>> nominal_model_options() { return kNominalModelOptions; }

}  // namespace anpc::recipe
