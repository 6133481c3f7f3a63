#pragma once
// The recipe from a scenario to a run, in the library so that a program using only the library
// gets the numbers `anpc track` prints: the identification data and the training of the posture
// identifier and of the neural feedforward (seeded by the scenario's seed), the controller a
// ControllerSpec describes with what it predicts and feeds forward through, and the closed-loop
// run. `anpc track`, `compare`, `sweep` and `reproduce` call these.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "anpc/control/controller.hpp"
#include "anpc/control/feedforward.hpp"
#include "anpc/control/neural_feedforward.hpp"
#include "anpc/control/predictor.hpp"
#include "anpc/ident/data.hpp"
#include "anpc/ident/metrics.hpp"
#include "anpc/ident/model.hpp"
#include "anpc/ident/training.hpp"
#include "anpc/learning/feedforward_training.hpp"
#include "anpc/recipe/controller_spec.hpp"
#include "anpc/sim/closed_loop.hpp"
#include "anpc/sim/scenario.hpp"
#include "anpc/trajectory/trajectory.hpp"

namespace anpc::recipe {

/// The length of the identification data [s]: 1000 samples at the paper's Ts = 0.5 s.
inline constexpr double kIdentificationDuration_s = 500.0;
/// The fewest samples the networks are trained on: a prediction step of at most 2.5 s (a
/// longer one is refused, naming the step).
inline constexpr int kFewestIdentificationSamples = 200;

/// `scenario` at the step `spec`'s controller predicts with (its prediction_step_s, resolved by
/// ControllerSpec::apply_scenario): the sample time the identifier and the feedforward learn at,
/// the sensor's delay the same time in its samples.
[[nodiscard]] sim::Scenario at_prediction_step(const sim::Scenario& scenario,
                                               const ControllerSpec& spec);

/// The data the identifier is trained on: the scenario's robot without its disturbance and
/// events (the paper adds the disturbance only in control), kIdentificationDuration_s of the
/// default PRBS at the scenario's Ts, measured by the scenario's sensor and conditioned for
/// learning (ident::condition_for_learning); training and validation seeds from the scenario's.
/// What the identification data of `scenario` are made on: its sample time, seed, robot (with
/// its disturbance and events as they are), engine and sensor, and the excitation for its robot
/// (ident::ExcitationSettings::for_robot of the scenario's nominal model and torque limits), with
/// its waypoint feedback on the nominal model.
[[nodiscard]] ident::DataSettings identification_data_settings(const sim::Scenario& scenario,
                                                               int samples);

struct IdentificationSets {
  ident::IdentificationData training, validation;
};
[[nodiscard]] IdentificationSets identification_sets(const sim::Scenario& scenario);
/// The validation set of identification_sets alone.
[[nodiscard]] ident::IdentificationData validation_set(const sim::Scenario& scenario);

/// The identifier of the recipe: the default form and training, seeded by the scenario's seed.
/// The recipe's identifier training: ident::TrainingSettings' defaults with `seed`.
[[nodiscard]] ident::TrainingSettings identifier_training_settings(std::uint64_t seed);
[[nodiscard]] ident::IdentifierModel train_identifier(const sim::Scenario& scenario,
                                                      const IdentificationSets& sets,
                                                      const ident::ProgressCallback& progress = {});
[[nodiscard]] ident::IdentifierModel train_identifier(const sim::Scenario& scenario);

/// The neural feedforward of the recipe: the default training through a fresh (unadapted)
/// identifier of `identifier`, seeded by the scenario's seed.
[[nodiscard]] control::FeedforwardModel train_feedforward(
    const sim::Scenario& scenario, const ident::IdentifierModel& identifier,
    const learning::FeedforwardProgressCallback& progress = {});

/// The trained networks a run uses: given (loaded from files) or trained for it.
struct TrainedModels {
  std::optional<ident::IdentifierModel> identifier;
  std::optional<control::FeedforwardModel> feedforward;
};

/// Whether `spec` runs through a trained identifier (the neural predictor, or the neural
/// feedforward, which is trained through it), and through a trained feedforward.
[[nodiscard]] bool needs_trained_identifier(const ControllerSpec& spec);
[[nodiscard]] bool needs_trained_feedforward(const ControllerSpec& spec);

/// `given`, with what `spec` needs and `given` lacks trained by the recipe (the identifier first,
/// the feedforward through it), at the step the controller predicts with (at_prediction_step).
/// Throws std::invalid_argument, naming both steps, when a given identifier or feedforward was
/// trained at another step.
[[nodiscard]] TrainedModels train_models(const sim::Scenario& scenario, const ControllerSpec& spec,
                                         TrainedModels given = {});

/// A controller with the objects it predicts and feeds forward through (it refers to them).
struct ControllerBundle {
  std::unique_ptr<control::Predictor> predictor;
  std::unique_ptr<control::Feedforward> feedforward;
  std::unique_ptr<control::Controller> controller;
};

/// The predictor of the anpc controller `spec` describes (after spec.apply_scenario): the
/// identifier of `models`, adapting as spec.adaptation says, or the nominal model; throws
/// std::invalid_argument when the neural predictor's identifier is missing.
[[nodiscard]] std::unique_ptr<control::Predictor> build_predictor(const ControllerSpec& spec,
                                                                  const TrainedModels& models);

/// The controller `spec` describes (after spec.apply_scenario), through `models` where it needs
/// trained networks; throws std::invalid_argument when a network it needs is missing.
[[nodiscard]] ControllerBundle build_controller(const ControllerSpec& spec,
                                                const TrainedModels& models);

/// The shortest horizon the recipe takes for a robot without torque limits [s]: at Ts = 0.1 s the
/// tuned controller tracks the lemniscate to 0.2 / 0.4 mm with 0.5 s, to 1.2 / 3.2 mm with 0.25
/// s and loses it by 20 cm with 0.05 s (docs/control.md, "Any control rate").
inline constexpr double kShortestHorizon_s = 0.5;
/// The window the reference's speeds are judged over [s] (a corner of the square turns within a
/// sample: its speed over one sample of 10 ms is no speed a robot is asked to keep).
inline constexpr double kReferenceSpeedWindow_s = 0.5;

/// What the start of a run of `spec` (resolved: ControllerSpec::apply_scenario) on `scenario`
/// along `reference` should tell its user, one line each with the figures and the setting to
/// change: a start at or beyond the bound at which a run is lost, an anpc horizon shorter than
/// the robot's settling time (settling_time_at_limits, at
/// least kShortestHorizon_s), and a reference faster than the speed limits (its peak speeds over
/// kReferenceSpeedWindow_s).
[[nodiscard]] std::vector<std::string> start_warnings(const sim::Scenario& scenario,
                                                      const ControllerSpec& spec,
                                                      const trajectory::Trajectory& reference);

struct Run {
  /// start_warnings of the run.
  std::vector<std::string> warnings;
  sim::RunResult run;
  ControllerSpec spec;   ///< with the scenario applied
  TrainedModels models;  ///< the networks it ran with
  /// How well the identifier it ran through predicts over the horizon, on the scenario's
  /// validation data (when it ran through one).
  std::optional<ident::PredictionCheck> identifier_check;
  /// The samples whose measurement updated the identifier's weights (its online adaptation
  /// behind the dead zone, ident::AdaptationSettings), when it ran through an adapting one.
  std::optional<long> adaptation_updates;
  /// The changes its change detector saw (ident::AdaptationSettings::change_after_steps).
  std::optional<long> changes_detected;
};

/// The adaptation holds (control::PredictiveSettings::adapt_hold_at_limits and
/// adapt_hold_error_m) keep a model from learning what is not the plant's. A model that
/// predicts no better than standing still (`check`'s relative error at least 1, what predicting
/// no motion scores) cannot bring the robot to the reference by itself, and has everything to
/// learn. For such a model with adaptation on, this lifts the holds in `spec` and says so in
/// `warnings`; otherwise it leaves both alone. run() calls it.
void lift_adaptation_holds(const ident::PredictionCheck& check, ControllerSpec& spec,
                           std::vector<std::string>& warnings);

/// The speed weights drop after the start (control::PredictiveSettings::speed_weight_after_start)
/// so that a robot that has fallen behind may catch up on a model that predicts its speeds. A
/// model whose error over the horizon is more than kSpeedWeightsDropBelow of the distance
/// covered plans speeds the robot does not make, and the speed weights' pull to the reference's
/// speeds is what steadies it (docs/control.md, "The speed weight after the start"). For such a
/// model as the predictor, this keeps the weights in full in `spec` and says so in `warnings`;
/// otherwise it leaves them alone. run() calls it.
inline constexpr double kSpeedWeightsDropBelow = 0.03;
void keep_speed_weights(const ident::PredictionCheck& check, ControllerSpec& spec,
                        std::vector<std::string>& warnings);

/// One closed-loop run of `scenario` against `reference` with the controller of `spec`, training
/// what `given` lacks (train_models).
[[nodiscard]] Run run(const sim::Scenario& scenario, const trajectory::Trajectory& reference,
                      const ControllerSpec& spec, const TrainedModels& given = {});
/// The same against the scenario's analytic trajectory (sim::make_trajectory; not kind File,
/// whose file the caller loads).
[[nodiscard]] Run run(const sim::Scenario& scenario, const ControllerSpec& spec,
                      const TrainedModels& given = {});

}  // namespace anpc::recipe
