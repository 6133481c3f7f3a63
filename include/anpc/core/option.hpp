#pragma once
// One settings struct's options as a table: every option's key (the YAML and JSON key),
// command-line flag, help line, type and range, and where it lives in the struct. The library
// checks its settings against their tables (check_options: a setting's range is written once,
// in its row); the tool builds from the same tables its flags, the keys a file may set and
// run.json's record (apps/io/option_table.hpp).

#include <cmath>
#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

#include "anpc/core/number_text.hpp"

namespace anpc {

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

/// Whether `o` (a Number, Integer or Numbers row) accepts the value `v`: in its range, not NaN.
template <typename S>
[[nodiscard]] bool accepts(const Option<S>& o, double v) {
  return !std::isnan(v) && v >= o.min && v <= o.max && !(o.above_min && v <= o.min);
}

/// What a value of `o` must be, as the messages word it: "a number >= 0", "a number > 0 or inf",
/// "an integer in [1, 50]", "a number in [1e-12, 1e6]", "one of: a, b", "a list of 3 numbers >= 0".
template <typename S>
[[nodiscard]] std::string expectation(const Option<S>& o) {
  std::string what;
  switch (o.type) {
    case OptionType::Boolean:
      return "true or false";
    case OptionType::Choice: {
      what = "one of: ";
      for (std::size_t i = 0; i < o.choices.size(); ++i) {
        what += (i ? ", " : "") + std::string(o.choices[i]);
      }
      return what;
    }
    case OptionType::Integer:
      return "an integer in [" + number_text(o.min) + ", " + number_text(o.max) + "]";
    case OptionType::Numbers:
      what = "a list of " + std::to_string(o.count) + " numbers";
      break;
    case OptionType::Number:
      what = "a number";
      break;
  }
  const std::string low = number_text(o.min);
  if (std::isinf(o.max)) return what + (o.above_min ? " > " : " >= ") + low + " or inf";
  if (o.max >= kUnbounded) return what + (o.above_min ? " > " : " >= ") + low;
  return what + " in " + (o.above_min ? "(" : "[") + low + ", " + number_text(o.max) + "]";
}

/// Throws std::invalid_argument "<who>: <key> must be <expectation>, got <value>" for the first
/// value of `settings` that its row of `table` does not accept: the settings' validate() in one
/// loop over the rows that give their ranges.
template <typename S>
void check_options(std::span<const Option<S>> table, const S& settings, std::string_view who) {
  S s = settings;  // the accessors take a mutable struct
  for (const auto& o : table) {
    const auto refuse = [&](double v) {
      throw std::invalid_argument(std::string(who) + ": " + std::string(o.key) + " must be " +
                                  expectation(o) + ", got " + number_text(v));
    };
    switch (o.type) {
      case OptionType::Number:
        if (!accepts(o, o.number(s))) refuse(o.number(s));
        break;
      case OptionType::Integer:
        if (!accepts(o, o.integer(s))) refuse(o.integer(s));
        break;
      case OptionType::Numbers:
        for (std::size_t i = 0; i < o.count; ++i) {
          if (!accepts(o, o.numbers(s)[i])) refuse(o.numbers(s)[i]);
        }
        break;
      case OptionType::Boolean:
      case OptionType::Choice:
        break;  // every value of the type is one
    }
  }
}

/// The builders of table rows: an option of each type with its names, range and accessor.
namespace options {

template <typename S>
constexpr Option<S> row(std::string_view key, std::string_view flag, std::string_view help,
                        OptionType type, double min = 0.0, double max = 0.0,
                        bool above_min = false) {
  Option<S> o;
  o.key = key;
  o.flag = flag;
  o.help = help;
  o.type = type;
  o.min = min;
  o.max = max;
  o.above_min = above_min;
  return o;
}
template <typename S>
constexpr Option<S> number(std::string_view key, std::string_view flag, std::string_view help,
                           double min, double max, double& (*at)(S&), bool above_min = false) {
  Option<S> o = row<S>(key, flag, help, OptionType::Number, min, max, above_min);
  o.number = at;
  return o;
}
template <typename S>
constexpr Option<S> integer(std::string_view key, std::string_view flag, std::string_view help,
                            int min, int max, int& (*at)(S&)) {
  Option<S> o = row<S>(key, flag, help, OptionType::Integer, min, max);
  o.integer = at;
  return o;
}
template <typename S>
constexpr Option<S> boolean(std::string_view key, std::string_view flag, std::string_view help,
                            bool& (*at)(S&)) {
  Option<S> o = row<S>(key, flag, help, OptionType::Boolean);
  o.boolean = at;
  return o;
}
template <typename S>
constexpr Option<S> choice(std::string_view key, std::string_view flag, std::string_view help,
                           std::span<const std::string_view> names,
                           std::string_view (*get)(const S&), void (*set)(S&, std::string_view)) {
  Option<S> o = row<S>(key, flag, help, OptionType::Choice);
  o.choices = names;
  o.choice = get;
  o.set_choice = set;
  return o;
}
template <typename S>
constexpr Option<S> numbers(std::string_view key, std::string_view help, std::size_t count,
                            double min, double max, double* (*at)(S&), bool above_min = false) {
  Option<S> o = row<S>(key, {}, help, OptionType::Numbers, min, max, above_min);
  o.count = count;
  o.numbers = at;
  return o;
}

}  // namespace options

}  // namespace anpc
