#pragma once
// One table per settings struct: every option's key (the YAML and JSON key), command-line flag,
// help line, type and range, and where it lives in the struct. The CLI builds from these tables
// its flags and their help, the keys a scenario file may set and run.json's record
// (apps/io/option_table.hpp), so that a name is written once; docs/scenarios.md lists the same
// keys (tests/recipe/options_test.cpp compares them).

#include <cstddef>
#include <span>
#include <string_view>

#include "anpc/control/baselines/kanayama.hpp"
#include "anpc/control/baselines/linear_mpc.hpp"
#include "anpc/recipe/controller_spec.hpp"

namespace anpc::recipe {

enum class OptionType { Number, Integer, Boolean, Choice, Numbers };

/// An upper bound at or above this is no bound ("any weight >= 0").
inline constexpr double kUnbounded = 1e12;

template <typename Settings>
struct Option {
  std::string_view key;   ///< the YAML and JSON key
  std::string_view flag;  ///< CLI11's names of its flag ("--q-theta"); empty: no flag
  std::string_view help;  ///< one line, units in brackets
  OptionType type = OptionType::Number;
  /// Number, Integer, Numbers: the accepted range, inclusive unless `above_min` (then > min).
  double min = 0.0;
  double max = 0.0;
  bool above_min = false;
  std::size_t count = 1;                      ///< Numbers: how many
  std::span<const std::string_view> choices;  ///< Choice: the accepted names
  // Where the value lives: the accessor of the option's type.
  double& (*number)(Settings&) = nullptr;                     ///< Number
  int& (*integer)(Settings&) = nullptr;                       ///< Integer
  bool& (*boolean)(Settings&) = nullptr;                      ///< Boolean
  std::string_view (*choice)(const Settings&) = nullptr;      ///< Choice: the value's name
  void (*set_choice)(Settings&, std::string_view) = nullptr;  ///< Choice: one of `choices`
  double* (*numbers)(Settings&) = nullptr;                    ///< Numbers: `count` values
};

/// The keys of a scenario's `controller:` section besides its `kanayama`, `linear_mpc` and
/// `nominal_model` mappings, in the order they are read and written.
[[nodiscard]] std::span<const Option<ControllerSpec>> controller_options();
/// The `kanayama:` mapping.
[[nodiscard]] std::span<const Option<control::KanayamaSettings>> kanayama_options();
/// The `linear_mpc:` mapping; `model` comes first: choosing the kinematic model resets the
/// other settings to LinearMpcSettings::kinematic() before they are read.
[[nodiscard]] std::span<const Option<control::LinearMpcSettings>> linear_mpc_options();
/// The `nominal_model:` mapping: ControllerSpec::nominal, what every controller believes the
/// robot is (default: the catalogue's, plant::Parameters{}).
[[nodiscard]] std::span<const Option<plant::Parameters>> nominal_model_options();

}  // namespace anpc::recipe
