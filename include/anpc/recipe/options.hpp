#pragma once
// One table per settings struct: every option's key (the YAML and JSON key), command-line flag,
// help line, type and range, and where it lives in the struct. The CLI builds from these tables
// its flags and their help, the keys a scenario file may set and run.json's record
// (apps/io/option_table.hpp), so that a name is written once; docs/scenarios.md lists the same
// keys (tests/recipe/options_test.cpp compares them).

#include <span>

#include "anpc/control/baselines/kanayama.hpp"
#include "anpc/control/baselines/linear_mpc.hpp"
#include "anpc/control/motion_limits.hpp"
#include "anpc/control/predictive_settings.hpp"
#include "anpc/core/option.hpp"
#include "anpc/ident/identifier.hpp"
#include "anpc/recipe/controller_spec.hpp"

namespace anpc::recipe {

using anpc::kUnbounded;
using anpc::Option;
using anpc::OptionType;

/// The keys of a scenario's `controller:` section that belong to the spec itself (the
/// controller's kind, its predictor and feedforward, the horizon in the spec's own terms, the
/// adaptation gate's times), in the order they are read and written. The section's other keys
/// are the rows of the settings' own tables (for_each_controller_table) and the `kanayama`,
/// `linear_mpc` and `nominal_model` mappings.
[[nodiscard]] std::span<const Option<ControllerSpec>> controller_options();
using control::motion_limit_options;
using control::predictive_options;
using ident::adaptation_options;

/// Calls f(table, part) for each table of the `controller:` section's keys with the part of
/// `spec` (a ControllerSpec, const or not) it reads and writes: the spec's own keys, the anpc
/// controller's settings, the speed limits of the context and the identifier's adaptation.
template <typename Spec, typename F>
void for_each_controller_table(Spec& spec, F&& f) {
  f(controller_options(), spec);
  f(predictive_options(), spec.anpc);
  f(motion_limit_options(), spec.context.motion);
  f(adaptation_options(), spec.adaptation);
}
/// The `kanayama:` and `linear_mpc:` mappings: the controllers' own tables.
using control::kanayama_options;
using control::linear_mpc_options;
/// The `nominal_model:` mapping: ControllerSpec::nominal, what every controller believes the
/// robot is (default: the catalogue's, plant::Parameters{}).
[[nodiscard]] std::span<const Option<plant::Parameters>> nominal_model_options();

}  // namespace anpc::recipe
