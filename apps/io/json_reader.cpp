#include "io/json_reader.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace anpc::io {

namespace {

using Json = nlohmann::json;

// Follows the key path while the file is parsed, so that a parse error can name the field it
// is in: "weights[3]", "scaling.input_scale[0]".
class KeyPath final : public nlohmann::json_sax<Json> {
 public:
  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override {
    levels_.push_back({false, 0, ""});
    return true;
  }
  bool key(string_t& k) override {
    levels_.back().key = k;
    return true;
  }
  bool end_object() override {
    levels_.pop_back();
    return value();
  }
  bool start_array(std::size_t) override {
    levels_.push_back({true, 0, ""});
    return true;
  }
  bool end_array() override {
    levels_.pop_back();
    return value();
  }
  bool parse_error(std::size_t position, const std::string&,
                   const nlohmann::detail::exception&) override {
    error_at_ = position == 0 ? 0 : position - 1;
    return false;
  }
  /// The byte (0-based) at which the parser stopped.
  [[nodiscard]] std::size_t error_at() const { return error_at_; }

  /// Where the parser stopped, e.g. "scaling.input_scale[2]" (empty at the top level).
  [[nodiscard]] std::string path() const {
    std::string p;
    for (const Level& l : levels_) {
      if (l.array) {
        p += "[" + std::to_string(l.index) + "]";
      } else if (!l.key.empty()) {
        p += (p.empty() ? "" : ".") + l.key;
      }
    }
    return p;
  }

 private:
  struct Level {
    bool array;
    std::size_t index;  // of the element being read, in an array
    std::string key;    // being read, in an object
  };
  bool value() {
    if (!levels_.empty() && levels_.back().array) ++levels_.back().index;
    return true;
  }
  std::vector<Level> levels_;
  std::size_t error_at_ = 0;
};

// The word of the text around byte `at` (letters, digits, signs and dots): the token that
// failed, e.g. "NaN", "-Infinity", "1e999", and where it begins.
struct Word {
  std::size_t begin;
  std::string text;
};
Word word_at(const std::string& text, std::size_t at) {
  const auto in_word = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == '.';
  };
  at = std::min(at, text.size());
  std::size_t begin = at;
  while (begin > 0 && in_word(text[begin - 1])) --begin;
  std::size_t end = at;
  while (end < text.size() && in_word(text[end])) ++end;
  return {begin, text.substr(begin, std::min<std::size_t>(end - begin, 40))};
}

bool names_a_non_finite_number(std::string word) {
  if (!word.empty() && (word[0] == '-' || word[0] == '+')) word.erase(0, 1);
  std::transform(word.begin(), word.end(), word.begin(), [](char c) {
    return static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  });
  return word.rfind("nan", 0) == 0 || word.rfind("inf", 0) == 0;
}

// "line L, column C" of byte `at` (0-based).
std::string line_and_column(const std::string& text, std::size_t at) {
  at = std::min(at, text.size());
  const auto line =
      1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n');
  const std::size_t line_start = text.rfind('\n', at == 0 ? 0 : at - 1);
  const std::size_t column = line_start == std::string::npos || at == 0 ? at + 1 : at - line_start;
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

// nlohmann's explanation without its "[json.exception...] parse error at line L, column C: "
// prefix.
std::string reason_of(const Json::exception& e) {
  std::string what = e.what();
  const std::size_t bracket = what.find("] ");
  if (bracket != std::string::npos) what.erase(0, bracket + 2);
  const std::size_t colon = what.find(": ");
  if (what.rfind("parse error", 0) == 0 && colon != std::string::npos) what.erase(0, colon + 2);
  return what;
}

}  // namespace

nlohmann::json parse_json(const std::string& text, const std::string& file) {
  try {
    return Json::parse(text);
  } catch (const Json::exception& e) {
    // Parsed again, to find the field and the place: the first parse's error has neither.
    KeyPath where;
    (void)Json::sax_parse(text, &where);
    const Word word = word_at(text, where.error_at());
    // An out_of_range error while parsing is a number too large for a double (1e999).
    const bool non_finite = names_a_non_finite_number(word.text) ||
                            dynamic_cast<const Json::out_of_range*>(&e) != nullptr;
    const std::string what = non_finite ? "expected a finite number, got '" + word.text + "'"
                                        : "not valid JSON: " + reason_of(e);
    const std::size_t at = non_finite ? word.begin : where.error_at();
    throw input_error(file, where.path(), what + " (" + line_and_column(text, at) + ")");
  }
}

nlohmann::json read_json_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!std::filesystem::is_regular_file(path) || !in) throw input_error(path, "", "cannot be read");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_json(buffer.str(), path);
}

}  // namespace anpc::io
