#pragma once
// Strict reading of YAML with yaml-cpp: every key is known, every value typed and range-checked,
// and every error names the file, the key (as a dotted path), the line and what was expected.

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "io/error.hpp"

namespace anpc::io {

class YamlReader {
 public:
  /// Parses `path`; throws InputError when it cannot be read or is not YAML.
  static YamlReader load_file(const std::string& path);
  YamlReader(YAML::Node node, std::string file, std::string path);

  /// Throws when the node is not a mapping or has a key not in `allowed`.
  void allow_only(std::initializer_list<const char*> allowed) const;
  void allow_only(const std::vector<std::string>& allowed) const;
  [[nodiscard]] bool has(const std::string& key) const;
  [[nodiscard]] bool is_map() const { return node_.IsMap(); }
  [[nodiscard]] bool is_scalar() const { return node_.IsScalar(); }
  [[nodiscard]] bool is_sequence() const { return node_.IsSequence(); }
  [[nodiscard]] std::size_t size() const { return node_.size(); }

  [[nodiscard]] YamlReader child(const std::string& key) const;
  [[nodiscard]] YamlReader element(std::size_t index) const;

  /// The value at `key` if present, checked to lie in [min, max].
  [[nodiscard]] std::optional<double> number(const std::string& key, double min, double max) const;
  [[nodiscard]] double number_or(const std::string& key, double fallback, double min,
                                 double max) const;
  [[nodiscard]] std::optional<std::int64_t> integer(const std::string& key, std::int64_t min,
                                                    std::int64_t max) const;
  [[nodiscard]] std::optional<std::string> string(const std::string& key) const;
  [[nodiscard]] std::optional<bool> boolean(const std::string& key) const;
  /// A sequence of exactly `n` numbers.
  [[nodiscard]] std::optional<std::vector<double>> numbers(const std::string& key,
                                                           std::size_t n) const;
  /// This node as a scalar string.
  [[nodiscard]] std::string scalar() const;

  /// An error about `key` of this node (or about this node when key is empty).
  [[nodiscard]] InputError error(const std::string& key, const std::string& expectation) const;
  [[nodiscard]] const std::string& file() const { return file_; }

 private:
  [[nodiscard]] std::string key_path(const std::string& key) const;
  YAML::Node node_;
  std::string file_;
  std::string path_;  // dotted path of this node, empty at the root
};

}  // namespace anpc::io
