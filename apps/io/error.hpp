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

/// "FILE: KEY: expected EXPECTATION" (the key may be empty).
[[nodiscard]] inline InputError input_error(const std::string& file, const std::string& key,
                                            const std::string& expectation) {
  std::string message = file;
  if (!key.empty()) message += (message.empty() ? "" : ": ") + std::string("key '") + key + "'";
  message += (message.empty() ? "" : ": ") + expectation;
  return InputError(message);
}

}  // namespace anpc::io
