#include "cli/flag_checks.hpp"

#include "io/number_text.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>

namespace anpc::cli {

namespace {

using io::number_text;

// `text` as a whole as a number (strtod's syntax, which takes inf and nan).
std::optional<double> parse_number(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) return std::nullopt;
  return v;
}

// `text` as a whole as a decimal integer; nullopt also when it does not fit in 64 bits.
std::optional<std::int64_t> parse_integer(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (errno == ERANGE || end != text.c_str() + text.size()) return std::nullopt;
  return static_cast<std::int64_t>(v);
}

std::string got(const std::string& text, bool is_number) {
  return ", got " + (is_number ? text : "'" + text + "'");
}

// `expectation` completes "expected ..."; `help` is what --help shows after the type.
CLI::Validator number_check(const std::string& expectation, const std::string& help,
                            std::function<bool(double)> accepts) {
  return CLI::Validator(
      [expectation, accepts = std::move(accepts)](std::string& text) {
        const auto v = parse_number(text);
        if (v && accepts(*v)) return std::string();
        return "expected " + expectation + got(text, v.has_value());
      },
      help);
}

CLI::Validator integer_check(const std::string& expectation, const std::string& help,
                             std::int64_t min, std::int64_t max) {
  return CLI::Validator(
      [expectation, min, max](std::string& text) {
        const auto v = parse_integer(text);
        if (v && *v >= min && *v <= max) return std::string();
        return "expected " + expectation + got(text, parse_number(text).has_value());
      },
      help);
}

}  // namespace

CLI::Validator positive() {
  return number_check("a number > 0", "> 0", [](double v) { return v > 0 && std::isfinite(v); });
}

CLI::Validator non_negative() {
  return number_check("a number >= 0", ">= 0", [](double v) { return v >= 0 && std::isfinite(v); });
}

CLI::Validator positive_or_inf() {
  return number_check("a number > 0 or inf", "> 0 or inf", [](double v) { return v > 0; });
}

CLI::Validator non_negative_or_inf() {
  return number_check("a number >= 0 or inf", ">= 0 or inf", [](double v) { return v >= 0; });
}

CLI::Validator number_in(double min, double max) {
  const std::string range = "[" + number_text(min) + ", " + number_text(max) + "]";
  return number_check("a number in " + range, "in " + range,
                      [min, max](double v) { return v >= min && v <= max; });
}

CLI::Validator integer_in(std::int64_t min, std::int64_t max) {
  const std::string range = "[" + std::to_string(min) + ", " + std::to_string(max) + "]";
  return integer_check("an integer in " + range, "in " + range, min, max);
}

CLI::Validator non_negative_integer() {
  return integer_check("an integer >= 0", ">= 0", 0, std::numeric_limits<std::int64_t>::max());
}

}  // namespace anpc::cli
