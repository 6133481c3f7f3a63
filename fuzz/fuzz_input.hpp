#pragma once
// What the fuzz targets share. The readers take a path, as the command line gives them, so the
// input is written to a file of this process (rewritten for each input). A reader may refuse an
// input only with an io::InputError whose message is one line starting with the file's name
// (the CLI prints it as it is and exits with code 2); anything else it throws, a crash, a leak or
// a sanitizer report is a bug, which libFuzzer reports and saves.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "io/error.hpp"

namespace anpc_fuzz {

/// The file of this process's inputs, removed at exit.
class InputFile {
 public:
  explicit InputFile(const char* extension)
      : path_((std::filesystem::temp_directory_path() /
               ("anpc-fuzz-" + std::to_string(::getpid()) + extension))
                  .string()) {}
  ~InputFile() {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
  }
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  /// Writes the input and returns the file's path.
  const std::string& write(const std::uint8_t* data, std::size_t size) {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    out.close();
    if (!out) {
      std::fprintf(stderr, "cannot write the fuzz input %s\n", path_.c_str());
      std::abort();
    }
    return path_;
  }

 private:
  std::string path_;
};

/// Runs `read(file)`; an InputError must be one line that starts with `file`.
template <typename Read>
void accepts_or_refuses_clearly(const std::string& file, Read read) {
  try {
    read(file);
  } catch (const anpc::io::InputError& e) {
    const std::string what = e.what();
    if (what.find('\n') != std::string::npos || what.rfind(file, 0) != 0) {
      std::fprintf(stderr, "unclear message for %s: %s\n", file.c_str(), e.what());
      std::abort();
    }
  }
}

/// Writes the input to this process's file (named with `extension`) and runs each reader on it.
template <typename... Reads>
void read_input(const std::uint8_t* data, std::size_t size, const char* extension, Reads... reads) {
  static InputFile input(extension);
  const std::string& file = input.write(data, size);
  (accepts_or_refuses_clearly(file, reads), ...);
}

}  // namespace anpc_fuzz
