#pragma once
// Checked reading of a JSON object for the model files: every accessor names the file and the
// key path in the InputError it throws when a field is missing, of the wrong type or out of
// range.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/error.hpp"

namespace anpc::io {

class JsonReader {
 public:
  JsonReader(const nlohmann::json& j, std::string file, std::string path = "")
      : j_(j), file_(std::move(file)), path_(std::move(path)) {}

  [[nodiscard]] InputError error(const std::string& key, const std::string& what) const {
    return input_error(file_, key_path(key), what);
  }
  [[nodiscard]] const nlohmann::json& field(const std::string& key) const {
    if (!j_.is_object()) throw input_error(file_, path_, "expected an object");
    const auto it = j_.find(key);
    if (it == j_.end()) throw error(key, "missing");
    return *it;
  }
  [[nodiscard]] JsonReader child(const std::string& key) const {
    const nlohmann::json& c = field(key);
    if (!c.is_object()) throw error(key, "expected an object");
    return {c, file_, key_path(key)};
  }
  [[nodiscard]] double number(const std::string& key) const {
    const nlohmann::json& v = field(key);
    if (!v.is_number()) throw error(key, "expected a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) throw error(key, "expected a finite number");
    return d;
  }
  /// An integer in [min, max].
  [[nodiscard]] std::int64_t integer(
      const std::string& key, std::int64_t min,
      std::int64_t max = std::numeric_limits<std::int64_t>::max()) const {
    const nlohmann::json& v = field(key);
    const std::string expected =
        max == std::numeric_limits<std::int64_t>::max()
            ? "expected an integer >= " + std::to_string(min)
            : "expected an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
    if (!v.is_number_integer()) throw error(key, expected);
    // An unsigned beyond int64 (up to 2^64 - 1) is too large, not negative.
    if (v.is_number_unsigned() &&
        v.get<std::uint64_t>() >
            static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
      throw error(key, expected);
    }
    const auto i = v.get<std::int64_t>();
    if (i < min || i > max) throw error(key, expected);
    return i;
  }
  [[nodiscard]] std::uint64_t unsigned_integer(const std::string& key) const {
    const nlohmann::json& v = field(key);
    if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<std::int64_t>() >= 0)) {
      throw error(key, "expected a non-negative integer");
    }
    return v.get<std::uint64_t>();
  }
  [[nodiscard]] bool boolean(const std::string& key) const {
    const nlohmann::json& v = field(key);
    if (!v.is_boolean()) throw error(key, "expected true or false");
    return v.get<bool>();
  }
  [[nodiscard]] std::string string(const std::string& key) const {
    const nlohmann::json& v = field(key);
    if (!v.is_string()) throw error(key, "expected a string");
    return v.get<std::string>();
  }
  /// An array of exactly n finite numbers, each > 0 (scales).
  [[nodiscard]] Eigen::VectorXd positive_numbers(const std::string& key, Eigen::Index n) const {
    Eigen::VectorXd v = numbers(key, n);
    if ((v.array() <= 0.0).any()) throw error(key, "expected every entry > 0");
    return v;
  }
  /// An array of exactly n finite numbers.
  [[nodiscard]] Eigen::VectorXd numbers(const std::string& key, Eigen::Index n) const {
    const nlohmann::json& v = field(key);
    if (!v.is_array()) throw error(key, "expected an array of " + std::to_string(n) + " numbers");
    if (static_cast<Eigen::Index>(v.size()) != n) {
      throw error(key,
                  "expected " + std::to_string(n) + " numbers, got " + std::to_string(v.size()));
    }
    Eigen::VectorXd out(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const nlohmann::json& e = v[static_cast<std::size_t>(i)];
      if (!e.is_number() || !std::isfinite(e.get<double>())) {
        throw error(key, "element " + std::to_string(i) + ": expected a finite number");
      }
      out[i] = e.get<double>();
    }
    return out;
  }

 private:
  [[nodiscard]] std::string key_path(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  const nlohmann::json& j_;
  std::string file_;
  std::string path_;
};

/// A vector as a JSON array of its entries.
[[nodiscard]] inline std::vector<double> to_vector(const Eigen::VectorXd& v) {
  return {v.data(), v.data() + v.size()};
}

/// Parses JSON text from `file`; throws InputError naming the file, the field and the line when
/// it is not JSON (a NaN, an infinity or a number beyond a double: "expected a finite number").
[[nodiscard]] nlohmann::json parse_json(const std::string& text, const std::string& file);
/// Parses a JSON file (parse_json); throws InputError naming the file when it cannot be read.
[[nodiscard]] nlohmann::json read_json_file(const std::string& path);

}  // namespace anpc::io
