#pragma once
// Which controller a run uses and its settings: from the scenario's `controller:` section and the
// command-line flags. Builds the controller with everything it owns (predictor, feedforward).

#include <memory>
#include <optional>
#include <string>

#include "anpc/control/baselines/kanayama.hpp"
#include "anpc/control/baselines/linear_mpc.hpp"
#include "anpc/control/controller.hpp"
#include "anpc/control/feedforward.hpp"
#include "anpc/control/predictive_controller.hpp"
#include "anpc/control/predictor.hpp"
#include "anpc/ident/identifier.hpp"
#include "anpc/sim/scenario.hpp"
#include "io/yaml_reader.hpp"

namespace anpc::cli {

enum class ControllerKind { Anpc, Kanayama, LinearMpc };
enum class PredictorKind { Neural, Nominal };
enum class FeedforwardKind { Neural, ModelInverse, None };

[[nodiscard]] std::string_view to_string(ControllerKind k);
[[nodiscard]] std::string_view to_string(PredictorKind k);
[[nodiscard]] std::string_view to_string(FeedforwardKind k);

struct ControllerSpec {
  ControllerKind kind = ControllerKind::Anpc;
  PredictorKind predictor = PredictorKind::Neural;
  FeedforwardKind feedforward = FeedforwardKind::Neural;
  /// Online adaptation of the neural identifier: `enabled` (off by default, docs/control.md)
  /// and how it adapts.
  ident::AdaptationSettings adaptation;
  bool adapt_feedforward = false;  ///< online adaptation of the neural feedforward
  control::PredictiveSettings anpc;
  control::KanayamaSettings kanayama;
  control::LinearMpcSettings linear_mpc;
  /// What the model-based parts believe the robot is: the scenario's plant parameters at t = 0
  /// (parameter events are not known to any controller).
  plant::Parameters nominal;

  /// Reads the `controller:` mapping (docs/scenarios.md); throws io::InputError.
  void read(const io::YamlReader& node);
  /// The speed limits of every controller (they are the robot's).
  void set_motion(const control::MotionLimits& limits);
  [[nodiscard]] const control::MotionLimits& motion() const { return anpc.motion; }
  /// Gives the sampling time, limits and nominal parameters of the scenario to every controller.
  void apply_scenario(const sim::Scenario& s);
};

/// The `controller:` section of a scenario file, over the defaults; a built-in scenario name or a
/// file without the section gives the defaults.
[[nodiscard]] ControllerSpec controller_spec_from(const std::string& scenario_name_or_file);

/// The default controller settings (docs/control.md says how they were chosen).
[[nodiscard]] ControllerSpec default_controller_spec();

/// A controller with the objects it predicts and feeds forward through.
struct ControllerBundle {
  std::unique_ptr<control::Predictor> predictor;
  std::unique_ptr<control::Feedforward> feedforward;
  std::unique_ptr<control::Controller> controller;
};

/// Builds the controller of `spec`; `predictor` is used when the spec asks for the neural one.
[[nodiscard]] ControllerBundle build_controller(const ControllerSpec& spec,
                                                std::unique_ptr<control::Predictor> neural,
                                                std::unique_ptr<control::Feedforward> neural_ff);

}  // namespace anpc::cli
