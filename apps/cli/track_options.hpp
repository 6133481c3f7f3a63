#pragma once
// The controller flags shared by `track`, `compare` and `sweep`: one per key of the scenario's
// `controller:` section (recipe::for_each_controller_table), with the model files.

#include <CLI/CLI.hpp>
#include <initializer_list>
#include <string>

#include "anpc/control/motion_limits.hpp"
#include "anpc/ident/identifier.hpp"
#include "anpc/recipe/controller_spec.hpp"
#include "cli/option_flags.hpp"

namespace anpc::cli {

struct ControllerOptions {
  // One set of flags per table of the section (recipe::for_each_controller_table).
  OptionFlags<recipe::ControllerSpec> flags;
  OptionFlags<control::PredictiveSettings> anpc_flags;
  OptionFlags<control::MotionLimits> motion_flags;
  OptionFlags<ident::AdaptationSettings> adaptation_flags;
  std::string model;              ///< identifier model file (model.json of anpc identify)
  std::string feedforward_model;  ///< feedforward model file (feedforward.json of anpc track)

  /// The flags of every controller key except those in `skip`, and the model files' when
  /// `with_model_files`.
  void add_to(CLI::App& app, std::initializer_list<const char*> skip, bool with_model_files);
  /// The scenario's controller section with these flags on top.
  void apply_to(recipe::ControllerSpec& spec) const {
    flags.apply(spec);
    anpc_flags.apply(spec.anpc);
    motion_flags.apply(spec.context.motion);
    adaptation_flags.apply(spec.adaptation);
  }
};

}  // namespace anpc::cli
