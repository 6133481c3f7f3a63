#pragma once
// The builders of the option tables (recipe/options.hpp, recipe/scenario_options.hpp): an option
// of each type with its names, range and accessor. Internal to the library.

#include <cstddef>
#include <span>
#include <string_view>

#include "anpc/recipe/options.hpp"

namespace anpc::recipe::detail {

// An option of `type` with its names and range; the builders below add the accessor.
template <typename S>
constexpr Option<S> option(std::string_view key, std::string_view flag, std::string_view help,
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
  Option<S> o = option<S>(key, flag, help, OptionType::Number, min, max, above_min);
  o.number = at;
  return o;
}
template <typename S>
constexpr Option<S> integer(std::string_view key, std::string_view flag, std::string_view help,
                            int min, int max, int& (*at)(S&)) {
  Option<S> o = option<S>(key, flag, help, OptionType::Integer, min, max);
  o.integer = at;
  return o;
}
template <typename S>
constexpr Option<S> boolean(std::string_view key, std::string_view flag, std::string_view help,
                            bool& (*at)(S&)) {
  Option<S> o = option<S>(key, flag, help, OptionType::Boolean);
  o.boolean = at;
  return o;
}
template <typename S>
constexpr Option<S> choice(std::string_view key, std::string_view flag, std::string_view help,
                           std::span<const std::string_view> names,
                           std::string_view (*get)(const S&), void (*set)(S&, std::string_view)) {
  Option<S> o = option<S>(key, flag, help, OptionType::Choice);
  o.choices = names;
  o.choice = get;
  o.set_choice = set;
  return o;
}
template <typename S>
constexpr Option<S> numbers(std::string_view key, std::string_view help, std::size_t count,
                            double min, double max, double* (*at)(S&), bool above_min = false) {
  Option<S> o = option<S>(key, {}, help, OptionType::Numbers, min, max, above_min);
  o.count = count;
  o.numbers = at;
  return o;
}

}  // namespace anpc::recipe::detail
