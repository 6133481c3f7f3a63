#pragma once
// The checks of the numeric flags, each with the message a person would write:
// "--ts: expected a number > 0, got -0.5" (CLI11 puts the flag's name in front). The value must
// be a number at all, so a word gets the same message ("got 'fast'").

#include <CLI/CLI.hpp>
#include <cstdint>

namespace anpc::cli {

/// A finite number > 0.
[[nodiscard]] CLI::Validator positive();
/// A finite number >= 0.
[[nodiscard]] CLI::Validator non_negative();
/// A number > 0, or inf (no limit).
[[nodiscard]] CLI::Validator positive_or_inf();
/// A number >= 0, or inf (no limit).
[[nodiscard]] CLI::Validator non_negative_or_inf();
/// A finite number in [min, max].
[[nodiscard]] CLI::Validator number_in(double min, double max);
/// An integer in [min, max].
[[nodiscard]] CLI::Validator integer_in(std::int64_t min, std::int64_t max);
/// An integer >= 0 (a seed, a count).
[[nodiscard]] CLI::Validator non_negative_integer();

}  // namespace anpc::cli
