// A run owns its output folder (docs/cli.md, "Outputs"): what an earlier run of the same command
// left there and this run does not rewrite (the report and figures after --no-plots, a study's
// scenario files of other variations) is removed; the user's own files are kept. Each case runs a
// command with every output, marks every file it wrote, runs it again with fewer outputs and
// checks that no marked file is left.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "anpc_test/cli_runner.hpp"

namespace {
using anpc_test::read_text;
using anpc_test::run_cli;
using anpc_test::TempDir;

constexpr const char* kFastController = " --predictor nominal --feedforward model-inverse";
constexpr const char* kMark = "written by the first run\n";

std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// Overwrites every file under `dir` with the mark; returns how many.
int mark_files(const std::filesystem::path& dir) {
  int count = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    write_text(e.path(), kMark);
    ++count;
  }
  return count;
}

// The files under `dir` that still hold the mark, but for `kept` (the user's).
std::vector<std::string> marked_files(const std::filesystem::path& dir,
                                      const std::vector<std::string>& kept = {}) {
  std::vector<std::string> left;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file() || read_text(e.path()) != kMark) continue;
    const std::string relative = std::filesystem::relative(e.path(), dir).string();
    if (std::find(kept.begin(), kept.end(), relative) == kept.end()) left.push_back(relative);
  }
  return left;
}

TEST(Outputs, TrackWithoutPlotsLeavesNoEarlierReportOrFigures) {
  TempDir dir;
  const auto out = dir / "run";
  const std::string track = std::string("track --duration 4") + kFastController + " --out ";
  const auto first = run_cli(track + quoted(out), dir);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  ASSERT_TRUE(std::filesystem::exists(out / "report.html"));
  ASSERT_GT(mark_files(out / "figures"), 0);
  mark_files(out);
  write_text(out / "notes.txt", kMark);
  write_text(out / "figures" / "sketch.txt", kMark);

  const auto second = run_cli(track + quoted(out) + " --no-plots", dir);
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_FALSE(std::filesystem::exists(out / "report.html"));
  EXPECT_EQ(marked_files(out, {"notes.txt", "figures/sketch.txt"}), std::vector<std::string>{});
  EXPECT_EQ(read_text(out / "notes.txt"), kMark);
  EXPECT_EQ(read_text(out / "figures" / "sketch.txt"), kMark);
}

TEST(Outputs, SweepWithoutPlotsLeavesNoEarlierFigures) {
  TempDir dir;
  const auto out = dir / "sweep";
  const std::string sweep =
      std::string("sweep --duration 4 --q 1 --r 0.001") + kFastController + " --out " + quoted(out);
  const auto first = run_cli(sweep, dir);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  ASSERT_GT(mark_files(out), 3);
  const auto second = run_cli(sweep + " --no-plots", dir);
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_EQ(marked_files(out), std::vector<std::string>{});
}

TEST(Outputs, AStudyOfOtherVariationsLeavesNoEarlierScenarioOrSummary) {
  TempDir dir;
  dir.write("two.yaml",
            "name: two\nbase: lemniscate\nscenario: {duration_s: 4, transient_s: 2}\nseeds: [1]\n"
            "controllers: [kanayama]\nvariations: [{name: a}, {name: b}]\n");
  dir.write("one.yaml",
            "name: one\nbase: lemniscate\nscenario: {duration_s: 4, transient_s: 2}\nseeds: [1]\n"
            "controllers: [kanayama]\nvariations: [{name: c}]\n");
  const auto out = dir / "study";
  const auto first =
      run_cli("study --suite " + quoted(dir / "two.yaml") + " --out " + quoted(out), dir);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  ASSERT_TRUE(std::filesystem::exists(out / "scenarios" / "a.kanayama.yaml"));
  ASSERT_TRUE(std::filesystem::exists(out / "summary.md"));
  mark_files(out);
  // A shard writes no summary, report or figures: those of the whole study must go.
  const auto second = run_cli(
      "study --suite " + quoted(dir / "one.yaml") + " --shard 0/1 --out " + quoted(out), dir);
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_EQ(marked_files(out), std::vector<std::string>{});
  EXPECT_TRUE(std::filesystem::exists(out / "scenarios" / "c.kanayama.yaml"));
  EXPECT_FALSE(std::filesystem::exists(out / "summary.md"));
}

}  // namespace

namespace {
// The files of configs/ are found by name from any folder, as the code's built-ins are; a folder
// or an unknown name says which it is and lists the names.
TEST(BuiltinFiles, AScenarioAndASuiteAreFoundByNameFromAnyFolder) {
  TempDir dir;
  const std::string from = dir.path().string();
  const auto scenario = anpc_test::run_program(
      ANPC_CLI,
      std::string("track --scenario robustness/square-delay-1 --duration 12 --controller "
                  "kanayama --no-plots --out run"),
      dir, from);
  ASSERT_EQ(scenario.exit_code, 0) << scenario.err;
  EXPECT_NE(read_text(dir / "run" / "scenario.yaml").find("delay_samples: 1"), std::string::npos);

  const auto suite = anpc_test::run_program(ANPC_CLI, "study --help", dir, from);
  EXPECT_NE(suite.out.find("--suite TEXT=robustness"), std::string::npos) << suite.out;
  const auto unknown = anpc_test::run_program(ANPC_CLI, "study --suite nosuch --out s", dir, from);
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_EQ(unknown.err,
            "anpc: --suite nosuch: no such file, and not a built-in name (adaptation, mujoco, "
            "robustness)\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "s"));

  std::filesystem::create_directories(dir / "folder");
  const auto folder =
      anpc_test::run_program(ANPC_CLI, "track --scenario folder --out f", dir, from);
  EXPECT_EQ(folder.exit_code, 2);
  EXPECT_EQ(folder.err,
            "anpc: --scenario folder: is a folder; expected a YAML file or a built-in name\n");
  const auto circle =
      anpc_test::run_program(ANPC_CLI, "track --scenario circle --out f", dir, from);
  EXPECT_EQ(circle.exit_code, 2);
  EXPECT_EQ(circle.err.rfind(
                "anpc: --scenario circle: no such file, and not a built-in name (lemniscate, "
                "square, mismatch, mujoco/lemniscate, mujoco/square, robustness/",
                0),
            0u)
      << circle.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "f"));
}
}  // namespace
