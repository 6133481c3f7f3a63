#pragma once
// One table per settings struct: every option's key (the YAML and JSON key), command-line flag,
// help line, type and range, and where it lives in the struct. The CLI builds from these tables
// its flags and their help, the keys a scenario file may set and run.json's record
// (apps/io/option_table.hpp), so that a name is written once; docs/scenarios.md lists the same
// keys (tests/recipe/options_test.cpp compares them).

#include <span>

#include "anpc/control/baselines/kanayama.hpp"
#include "anpc/control/baselines/linear_mpc.hpp"
#include "anpc/core/option.hpp"
#include "anpc/recipe/controller_spec.hpp"

namespace anpc::recipe {

using anpc::kUnbounded;
using anpc::Option;
using anpc::OptionType;

/// The keys of a scenario's `controller:` section that belong to the spec (the controller's kind,
/// its predictor and feedforward, the horizon in the spec's own terms, the speed limits, the
/// adaptation), in the order they are read and written. The section's other keys are the anpc
/// controller's settings, predictive_options() read into ControllerSpec::anpc, and the
/// `kanayama`, `linear_mpc` and `nominal_model` mappings.
[[nodiscard]] std::span<const Option<ControllerSpec>> controller_options();
/// The anpc controller's keys of the `controller:` section: its settings' own table.
using control::predictive_options;
/// The `kanayama:` and `linear_mpc:` mappings: the controllers' own tables.
using control::kanayama_options;
using control::linear_mpc_options;
/// The `nominal_model:` mapping: ControllerSpec::nominal, what every controller believes the
/// robot is (default: the catalogue's, plant::Parameters{}).
[[nodiscard]] std::span<const Option<plant::Parameters>> nominal_model_options();

}  // namespace anpc::recipe
