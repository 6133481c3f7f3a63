// examples/track_lemniscate.cpp, twenty lines of the library's public API, prints the figures
// `anpc track --scenario lemniscate` prints for the paper's lemniscate at N = 5, to the last
// digit: the tuned recipe and the training live in the library, not only in the CLI.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "anpc_test/cli_runner.hpp"

namespace {

// The lines of `text` that start with one of `labels` (after the indent).
std::vector<std::string> lines_starting(const std::string& text,
                                        const std::vector<std::string>& labels) {
  std::istringstream in(text);
  std::vector<std::string> out;
  std::string line;
  while (std::getline(in, line)) {
    for (const auto& label : labels) {
      if (line.rfind("  " + label, 0) == 0) out.push_back(line);
    }
  }
  return out;
}

TEST(LibraryExample, PrintsTheFiguresOfAnpcTrack) {
  const std::filesystem::path example =
      std::filesystem::path(ANPC_EXAMPLES_DIR) / "example_track_lemniscate";
  if (!std::filesystem::exists(example)) GTEST_SKIP() << "examples not built";
  anpc_test::TempDir dir;
  const anpc_test::CliResult library = anpc_test::run_program(example.string(), "", dir);
  ASSERT_EQ(library.exit_code, 0) << library.err;
  const anpc_test::CliResult cli = anpc_test::run_cli(
      "track --scenario lemniscate --horizon 5 --no-plots --out '" + (dir / "track").string() + "'",
      dir);
  ASSERT_EQ(cli.exit_code, 0) << cli.err;

  const std::vector<std::string> labels{"MSE, all samples", "RMS after", "max |error|"};
  const auto expected = lines_starting(cli.out, labels);
  ASSERT_EQ(expected.size(), 3u) << cli.out;
  EXPECT_EQ(lines_starting(library.out, labels), expected) << library.out;
  // The effort is on track's last figures line, with the step time after it.
  const std::string effort = lines_starting(library.out, {"control effort"}).at(0);
  const std::string track_effort = lines_starting(cli.out, {"control effort"}).at(0);
  EXPECT_EQ(track_effort.rfind(effort.substr(0, effort.find(" N^2")), 0), 0u)
      << effort << " vs " << track_effort;
}

}  // namespace
