#pragma once
// The settings tables of recipe/options.hpp at the edges: a YAML mapping read into a settings
// struct (every key typed and range-checked), the struct written as JSON for run.json and
// scenario.yaml, and the command-line flags with their help, all from the one table.

#include <cmath>
#include <limits>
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

/// What a value of `o` must be, worded as the command line's checks word it
/// (cli/flag_checks.hpp): the library's wording (anpc/core/option.hpp).
using anpc::expectation;

/// Reads every key of `table` that the mapping `r` has into `settings`, in the table's order;
/// throws InputError (file, key, line, expectation) on a bad value. The caller checks the
/// mapping's keys (allow_only with option_keys).
template <typename S>
void read_options(const YamlReader& r, std::span<const recipe::Option<S>> table, S& settings) {
  for (const auto& o : table) {
    const std::string key(o.key);
    if (!r.has(key)) continue;
    const auto check = [&](double v) {
      if (!accepts(o, v)) throw r.error(key, "expected " + expectation(o));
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

}  // namespace anpc::io
