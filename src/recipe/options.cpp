#include "anpc/recipe/options.hpp"

#include <array>
#include <limits>

namespace anpc::recipe {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kBig = kUnbounded;  // "any non-negative weight"

using options::boolean;
using options::choice;
using options::integer;
using options::number;
using options::numbers;

using C = ControllerSpec;
// Each choice's names are its enum's own to_string, so that a name is written once.
const std::array kKinds{to_string(ControllerKind::Anpc), to_string(ControllerKind::Kanayama),
                        to_string(ControllerKind::LinearMpc)};
const std::array kPredictors{to_string(PredictorKind::Neural), to_string(PredictorKind::Nominal)};
const std::array kFeedforwards{to_string(FeedforwardKind::Neural),
                               to_string(FeedforwardKind::ModelInverse),
                               to_string(FeedforwardKind::None)};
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
    number<C>("tail_s", "--tail", "time judged past the horizon with tau' = 0 [s]", 0.0, kBig,
              [](C& s) -> double& { return s.tail_s; }),
    number<C>("adapt_gate_window_s", "--adapt-gate-window",
              "the time the gate's one-step error is smoothed over [s] (at least one "
              "prediction step)",
              0.0, kBig, [](C& s) -> double& { return s.adapt_gate_window_s; }),
    number<C>("adapt_change_after_s", "--adapt-change-after",
              "a change is detected when the gate has been open this long [s]: the recursive "
              "least squares' covariance is then set to adapt_change_covariance, to relearn "
              "quickly (0: no detection)",
              0.0, kBig, [](C& s) -> double& { return s.adapt_change_after_s; }),
    boolean<C>("adapt_feedforward", "--adapt-feedforward",
               "online adaptation of the neural feedforward (true/false; default false)",
               [](C& s) -> bool& { return s.adapt_feedforward; }),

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
std::span<const Option<plant::Parameters>> nominal_model_options() { return kNominalModelOptions; }

}  // namespace anpc::recipe
