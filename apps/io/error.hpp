#pragma once
// Errors at the edges: bad files, keys, values and flags. The CLI prints what() as one line on
// stderr and exits with code 2.

#include <stdexcept>
#include <string>

namespace anpc::io {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "FILE: KEY: expected EXPECTATION" (the key may be empty), on one line: a control character
/// that a value quoted in it brings (a YAML string can hold a line break) is written escaped.
[[nodiscard]] inline InputError input_error(const std::string& file, const std::string& key,
                                            const std::string& expectation) {
  std::string message = file;
  if (!key.empty()) message += (message.empty() ? "" : ": ") + std::string("key '") + key + "'";
  message += (message.empty() ? "" : ": ") + expectation;
  std::string line;
  for (const char c : message) {
    if (c == '\n') {
      line += "\\n";
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      constexpr const char* kHex = "0123456789abcdef";
      line += "\\x";
      line += kHex[(static_cast<unsigned char>(c) >> 4) & 0xf];
      line += kHex[static_cast<unsigned char>(c) & 0xf];
    } else {
      line += c;
    }
  }
  return InputError(line);
}

}  // namespace anpc::io
