#pragma once
// The settings tables of recipe/options.hpp at the edges: a YAML mapping read into a settings
// struct (every key typed and range-checked), the struct written as JSON for run.json and
// scenario.yaml, and the command-line flags with their help, all from the one table.

#include <CLI/CLI.hpp>

#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "anpc/recipe/options.hpp"
#include "io/yaml_reader.hpp"

namespace anpc::io {

/// The keys of `table`, followed by `extra` (the sub-mappings a section also has).
template <typename S>
std::vector<std::string> option_keys(std::span<const recipe::Option<S>> table,
                                     std::initializer_list<const char*> extra = {}) {
  std::vector<std::string> keys;
  for (const auto& o : table) keys.emplace_back(o.key);
  for (const char* e : extra) keys.emplace_back(e);
  return keys;
}

/// "a number in [0, 1]", "a number > 0", "an integer in [1, 50]", "one of: a, b".
template <typename S>
std::string expectation(const recipe::Option<S>& o) {
  std::ostringstream s;
  const auto bound = [&](double v) -> std::string {
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    std::ostringstream b;
    b << v;
    return b.str();
  };
  switch (o.type) {
    case recipe::OptionType::Boolean:
      return "true or false";
    case recipe::OptionType::Choice: {
      s << "one of: ";
      for (std::size_t i = 0; i < o.choices.size(); ++i) s << (i ? ", " : "") << o.choices[i];
      return s.str();
    }
    case recipe::OptionType::Numbers:
      s << "a list of " << o.count << " numbers";
      break;
    case recipe::OptionType::Integer:
      s << "an integer";
      break;
    case recipe::OptionType::Number:
      s << "a number";
      break;
  }
  if (o.above_min && std::isinf(o.max)) {
    s << " > " << bound(o.min);
  } else if (o.above_min) {
    s << " in (" << bound(o.min) << ", " << bound(o.max) << "]";
  } else if (std::isinf(o.max) && o.min == 0.0) {
    s << " >= 0 (.inf: none)";
  } else {
    s << " in [" << bound(o.min) << ", " << bound(o.max) << "]";
  }
  return s.str();
}

/// Reads every key of `table` that the mapping `r` has into `settings`, in the table's order;
/// throws InputError (file, key, line, expectation) on a bad value. The caller checks the
/// mapping's keys (allow_only with option_keys).
template <typename S>
void read_options(const YamlReader& r, std::span<const recipe::Option<S>> table, S& settings) {
  for (const auto& o : table) {
    const std::string key(o.key);
    if (!r.has(key)) continue;
    const auto check = [&](double v) {
      if (std::isnan(v) || v < o.min || v > o.max || (o.above_min && v <= o.min)) {
        throw r.error(key, "expected " + expectation(o));
      }
      return v;
    };
    switch (o.type) {
      case recipe::OptionType::Number:
        o.number(settings) = check(*r.number(key, -std::numeric_limits<double>::infinity(),
                                             std::numeric_limits<double>::infinity()));
        break;
      case recipe::OptionType::Integer:
        o.integer(settings) = static_cast<int>(
            *r.integer(key, static_cast<std::int64_t>(o.min), static_cast<std::int64_t>(o.max)));
        break;
      case recipe::OptionType::Boolean:
        o.boolean(settings) = *r.boolean(key);
        break;
      case recipe::OptionType::Choice: {
        const std::string name = *r.string(key);
        bool known = false;
        for (const auto c : o.choices) known = known || c == name;
        if (!known) throw r.error(key, "expected " + expectation(o) + ", got '" + name + "'");
        o.set_choice(settings, name);
        break;
      }
      case recipe::OptionType::Numbers: {
        const std::vector<double> values = *r.numbers(key, o.count);
        double* out = o.numbers(settings);
        for (std::size_t i = 0; i < o.count; ++i) out[i] = check(values[i]);
        break;
      }
    }
  }
}

/// Every option of `table` as a JSON object (infinities stay doubles: JSON files write them as
/// null, scenario.yaml as .inf).
template <typename S>
nlohmann::json options_to_json(std::span<const recipe::Option<S>> table, const S& settings) {
  S s = settings;  // the accessors take a mutable struct
  nlohmann::json j = nlohmann::json::object();
  for (const auto& o : table) {
    const std::string key(o.key);
    switch (o.type) {
      case recipe::OptionType::Number:
        j[key] = o.number(s);
        break;
      case recipe::OptionType::Integer:
        j[key] = o.integer(s);
        break;
      case recipe::OptionType::Boolean:
        j[key] = o.boolean(s);
        break;
      case recipe::OptionType::Choice:
        j[key] = std::string(o.choice(s));
        break;
      case recipe::OptionType::Numbers: {
        const double* v = o.numbers(s);
        j[key] = std::vector<double>(v, v + o.count);
        break;
      }
    }
  }
  return j;
}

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
  static CLI::Validator range_check(const recipe::Option<S>& o) {
    const recipe::Option<S> copy = o;
    return CLI::Validator(
        [copy](std::string& text) -> std::string {
          double v = 0.0;
          std::size_t used = 0;
          try {
            v = std::stod(text, &used);
          } catch (const std::exception&) {
            used = 0;
          }
          const bool integral = copy.type != recipe::OptionType::Integer || v == std::floor(v);
          if (used != text.size() || std::isnan(v) || !integral || v < copy.min || v > copy.max ||
              (copy.above_min && v <= copy.min)) {
            return "expected " + expectation(copy) + ", got " + text;
          }
          return {};
        },
        "", "");
  }
  // By the table's entry (the tables are static): std::map keeps the table's addresses apart.
  std::map<const recipe::Option<S>*, Value> values_;
};

}  // namespace anpc::io
