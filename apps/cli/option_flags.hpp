#pragma once
// The command-line flags of a settings table (recipe/options.hpp): one flag per option that has
// one, with its help and the check of cli/flag_checks.hpp for its range.

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "anpc/recipe/options.hpp"
#include "cli/flag_checks.hpp"

namespace anpc::cli {

/// The command-line flags of `table`'s options that have one: each stores its value, and
/// apply() writes the ones given over a settings struct.
template <typename S>
class OptionFlags {
 public:
  /// Adds the flags to `app`, except those whose key is in `skip`.
  void add_to(CLI::App& app, std::span<const recipe::Option<S>> table,
              std::initializer_list<const char*> skip = {}) {
    for (const auto& o : table) {
      if (o.flag.empty()) continue;
      bool skipped = false;
      for (const char* k : skip) skipped = skipped || o.key == k;
      if (skipped) continue;
      auto& value = values_[&o];
      const std::string help = std::string(o.help);
      CLI::Option* flag = nullptr;
      switch (o.type) {
        case recipe::OptionType::Number:
        case recipe::OptionType::Integer:
        case recipe::OptionType::Numbers:
          flag = app.add_option(std::string(o.flag), value.number, help);
          flag->check(range_check(o));
          break;
        case recipe::OptionType::Boolean:
          flag = app.add_option(std::string(o.flag), value.boolean, help);
          break;
        case recipe::OptionType::Choice: {
          std::vector<std::string> names(o.choices.begin(), o.choices.end());
          flag = app.add_option(std::string(o.flag), value.choice, help);
          flag->check(CLI::IsMember(names));
          break;
        }
      }
      flag->type_name(type_name(o));
    }
  }

  /// The flags given, over `settings`.
  void apply(S& settings) const {
    for (const auto& [o, v] : values_) {
      if (v.number) {
        if (o->type == recipe::OptionType::Integer) {
          o->integer(settings) = static_cast<int>(*v.number);
        } else {
          o->number(settings) = *v.number;
        }
      }
      if (v.boolean) o->boolean(settings) = *v.boolean;
      if (v.choice) o->set_choice(settings, *v.choice);
    }
  }

 private:
  struct Value {
    std::optional<double> number;
    std::optional<bool> boolean;
    std::optional<std::string> choice;
  };
  static std::string type_name(const recipe::Option<S>& o) {
    switch (o.type) {
      case recipe::OptionType::Integer:
        return "INT";
      case recipe::OptionType::Boolean:
        return "BOOLEAN";
      case recipe::OptionType::Choice:
        return "NAME";
      default:
        return "NUMBER";
    }
  }
  // The check of cli/flag_checks.hpp that words the option's range as io::expectation does.
  static CLI::Validator range_check(const recipe::Option<S>& o) {
    if (o.type == recipe::OptionType::Integer) {
      return integer_in(static_cast<std::int64_t>(o.min), static_cast<std::int64_t>(o.max));
    }
    if (o.min == 0.0 && std::isinf(o.max))
      return o.above_min ? positive_or_inf() : non_negative_or_inf();
    if (o.min == 0.0 && o.max >= recipe::kUnbounded)
      return o.above_min ? positive() : non_negative();
    return number_in(o.min, o.max);
  }
  // By the table's entry (the tables are static): std::map keeps the table's addresses apart.
  std::map<const recipe::Option<S>*, Value> values_;
};

}  // namespace anpc::cli
