#include "io/yaml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

namespace anpc::io {

namespace {
// Whether `s` is well-formed UTF-8 (no overlong forms, surrogates or code points past U+10FFFF).
// YAML text is Unicode, and the strings read end up in JSON (run.json), which must be UTF-8.
bool is_utf8(const std::string& s) {
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t n = 0;                   // continuation bytes
    unsigned char lo = 0x80, hi = 0xbf;  // range of the first continuation byte
    if (c >= 0xc2 && c <= 0xdf) {
      n = 1;
    } else if (c >= 0xe0 && c <= 0xef) {
      n = 2;
      if (c == 0xe0) lo = 0xa0;
      if (c == 0xed) hi = 0x9f;
    } else if (c >= 0xf0 && c <= 0xf4) {
      n = 3;
      if (c == 0xf0) lo = 0x90;
      if (c == 0xf4) hi = 0x8f;
    } else {
      return false;
    }
    if (s.size() - i <= n) return false;
    for (std::size_t k = 1; k <= n; ++k) {
      const auto b = static_cast<unsigned char>(s[i + k]);
      if (k == 1 ? (b < lo || b > hi) : (b < 0x80 || b > 0xbf)) return false;
    }
    i += n + 1;
  }
  return true;
}

std::string line_of(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? " (line " + std::to_string(mark.line + 1) + ")" : "";
}
}  // namespace

YamlReader YamlReader::load_file(const std::string& path) {
  std::ifstream in(path);
  if (!std::filesystem::is_regular_file(path) || !in) {
    throw input_error(path, "", "cannot read the file");
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  try {
    YAML::Node root = YAML::Load(buffer.str());
    if (!root.IsMap()) throw input_error(path, "", "expected a YAML mapping at the top level");
    return YamlReader(root, path, "");
  } catch (const YAML::DeepRecursion& e) {
    // yaml-cpp's own message for this is "bad file".
    throw input_error(path, "",
                      "not valid YAML at line " + std::to_string(e.mark.line + 1) +
                          ": nested too deep for the reader (yaml-cpp stops at a depth of " +
                          std::to_string(e.depth()) + ")");
  } catch (const YAML::Exception& e) {
    throw input_error(path, "",
                      "not valid YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

YamlReader::YamlReader(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

std::string YamlReader::key_path(const std::string& key) const {
  if (path_.empty()) return key;
  if (key.empty()) return path_;
  return path_ + "." + key;
}

InputError YamlReader::error(const std::string& key, const std::string& expectation) const {
  YAML::Node at = node_;
  if (!key.empty() && node_.IsMap() && node_[key]) at = node_[key];
  return input_error(file_, key_path(key), expectation + line_of(at));
}

void YamlReader::allow_only(std::initializer_list<const char*> allowed) const {
  allow_only(std::vector<std::string>(allowed.begin(), allowed.end()));
}

void YamlReader::allow_only(const std::vector<std::string>& allowed) const {
  if (!node_.IsMap()) throw error("", "expected a mapping");
  // yaml-cpp keeps a key given twice and finds the first: the second would be ignored silently.
  std::vector<std::pair<std::string, YAML::Mark>> seen;
  for (const auto& item : node_) {
    if (!item.first.IsScalar()) {
      throw input_error(file_, path_,
                        "expected names as keys, got a list or mapping" + line_of(item.first));
    }
    const std::string key = item.first.as<std::string>();
    for (const auto& [earlier, mark] : seen) {
      if (earlier == key) {
        throw input_error(file_, key_path(key),
                          "given twice (lines " + std::to_string(mark.line + 1) + " and " +
                              std::to_string(item.first.Mark().line + 1) + ")");
      }
    }
    seen.emplace_back(key, item.first.Mark());
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list;
      for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw input_error(file_, key_path(key),
                        "unknown key; expected one of: " + list + line_of(item.first));
    }
  }
}

bool YamlReader::has(const std::string& key) const {
  return node_.IsMap() && static_cast<bool>(node_[key]);
}

YamlReader YamlReader::child(const std::string& key) const {
  return YamlReader(node_[key], file_, key_path(key));
}

YamlReader YamlReader::element(std::size_t index) const {
  return YamlReader(node_[index], file_, key_path("") + "[" + std::to_string(index) + "]");
}

std::string YamlReader::scalar() const {
  if (!node_.IsScalar()) throw error("", "expected a single value");
  std::string value = node_.as<std::string>();
  if (!is_utf8(value)) throw error("", "expected UTF-8 text");
  return value;
}

std::optional<double> YamlReader::number(const std::string& key, double min, double max) const {
  if (!has(key)) return std::nullopt;
  const YAML::Node v = node_[key];
  double value = 0.0;
  std::ostringstream range;
  range << "a number in [" << min << ", " << max << "]";
  if (!v.IsScalar()) throw error(key, "expected " + range.str());
  try {
    value = v.as<double>();
  } catch (const YAML::Exception&) {
    throw error(key, "expected " + range.str() + ", got '" + v.as<std::string>() + "'");
  }
  // An infinity is a number of the range only when the range reaches it (a bound that is off).
  if (std::isnan(value) || value < min || value > max) {
    throw error(key, "expected " + range.str() + ", got " + v.as<std::string>());
  }
  return value;
}

double YamlReader::number_or(const std::string& key, double fallback, double min,
                             double max) const {
  return number(key, min, max).value_or(fallback);
}

std::optional<std::int64_t> YamlReader::integer(const std::string& key, std::int64_t min,
                                                std::int64_t max) const {
  if (!has(key)) return std::nullopt;
  const YAML::Node v = node_[key];
  const std::string expect =
      "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  if (!v.IsScalar()) throw error(key, "expected " + expect);
  std::int64_t value = 0;
  try {
    value = v.as<std::int64_t>();
  } catch (const YAML::Exception&) {
    throw error(key, "expected " + expect + ", got '" + v.as<std::string>() + "'");
  }
  if (value < min || value > max)
    throw error(key, "expected " + expect + ", got " + v.as<std::string>());
  return value;
}

std::optional<std::string> YamlReader::string(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  const YAML::Node v = node_[key];
  if (!v.IsScalar()) throw error(key, "expected a string");
  std::string value = v.as<std::string>();
  if (!is_utf8(value)) throw error(key, "expected UTF-8 text");
  return value;
}

std::optional<bool> YamlReader::boolean(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  const YAML::Node v = node_[key];
  try {
    if (!v.IsScalar()) throw YAML::Exception(v.Mark(), "");
    return v.as<bool>();
  } catch (const YAML::Exception&) {
    throw error(key, "expected true or false");
  }
}

std::optional<std::vector<double>> YamlReader::numbers(const std::string& key,
                                                       std::size_t n) const {
  if (!has(key)) return std::nullopt;
  const YAML::Node v = node_[key];
  const std::string expect = "a list of " + std::to_string(n) + " numbers";
  if (!v.IsSequence() || v.size() != n) throw error(key, "expected " + expect);
  std::vector<double> out;
  for (const auto& item : v) {
    if (!item.IsScalar()) throw error(key, "expected " + expect + ", got a nested list or mapping");
    try {
      out.push_back(item.as<double>());
    } catch (const YAML::Exception&) {
      throw error(key, "expected " + expect + ", got '" + item.as<std::string>() + "'");
    }
    if (!std::isfinite(out.back())) throw error(key, "expected " + expect + " (finite)");
  }
  return out;
}

}  // namespace anpc::io
