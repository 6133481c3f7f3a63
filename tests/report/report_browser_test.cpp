// `anpc reproduce` end to end, then its report.html in headless Chromium (Debian's, driven by
// playwright-core from tests/report/node_modules; scripts/install-deps.sh installs both): no
// console errors, every figure present and non-empty, each robot moves with its time slider. One
// reproduce run serves every check. The screenshots go to BUILD/test-artifacts/.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "anpc_test/cli_runner.hpp"

namespace {
using anpc_test::run_cli;
using anpc_test::TempDir;
using nlohmann::json;

json read_json(const std::filesystem::path& p) { return json::parse(anpc_test::read_text(p)); }

class Reproduce : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    result_ = new anpc_test::CliResult(
        run_cli("reproduce --q 10,100 --r 0.1,1 --out '" + out().string() + "' </dev/null", *dir_));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete dir_;
  }
  static std::filesystem::path out() { return *dir_ / "reproduce"; }
  static TempDir* dir_;
  static anpc_test::CliResult* result_;
};
TempDir* Reproduce::dir_ = nullptr;
anpc_test::CliResult* Reproduce::result_ = nullptr;

TEST_F(Reproduce, WritesEveryFigureOfThePaperAndTheResults) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const json results = read_json(out() / "results.json");
  std::set<std::string> names;
  for (const auto& f : results["figures"]) {
    names.insert(f["name"].get<std::string>().substr(0, 6));
    for (const char* kind : {"svg", "png"}) {
      const auto file = out() / f[kind].get<std::string>();
      ASSERT_TRUE(std::filesystem::exists(file)) << file;
      EXPECT_GT(std::filesystem::file_size(file), 1000u) << file;
    }
  }
  for (const char* fig : {"fig07_", "fig08_", "fig09_", "fig10_", "fig11a", "fig11b", "fig12a",
                          "fig12b", "fig13_", "fig14a", "fig14b", "fig15a", "fig15b", "fig16_"}) {
    EXPECT_TRUE(names.count(fig)) << fig;
  }
  // Four cases, each with the paper's MSE and the ratio of ours to it.
  ASSERT_EQ(results["cases"].size(), 4u);
  for (const auto& c : results["cases"]) {
    for (const char* axis : {"x", "y", "theta"}) {
      const double ours = c["mse"][axis], paper = c["paper_mse"][axis], ratio = c["ratio"][axis];
      EXPECT_GT(paper, 0.0);
      EXPECT_DOUBLE_EQ(ratio, ours / paper);
    }
    EXPECT_TRUE(c["control_effort"].is_number());
    EXPECT_TRUE(c["rms_after_transient"]["y"].is_number());
  }
  EXPECT_GT(results["sweep"]["runs"].size(), 1u);
  EXPECT_TRUE(std::filesystem::exists(out() / "report.html"));
}

TEST_F(Reproduce, CasesAreTheRunsTheirRecordsDescribe) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const json results = read_json(out() / "results.json");
  for (const auto& c : results["cases"]) {
    const std::string id =
        c["scenario"].get<std::string>() + "-n" + std::to_string(c["horizon"].get<int>());
    const json metrics = read_json(out() / "runs" / id / "metrics.json");
    EXPECT_EQ(metrics["mse"], c["mse"]) << id;
    EXPECT_EQ(metrics["control_effort"], c["control_effort"]) << id;
    EXPECT_EQ(read_json(out() / "runs" / id / "run.json")["command"], "track");
  }
}

TEST_F(Reproduce, ReportOpensInHeadlessChromiumAndItsRobotsMove) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const std::filesystem::path scripts = std::filesystem::path(ANPC_SOURCE_DIR) / "tests/report";
  ASSERT_TRUE(std::filesystem::exists(scripts / "node_modules/playwright-core"))
      << "playwright-core is missing: run scripts/install-deps.sh (npm ci in tests/report)";
  const auto artifacts = std::filesystem::path(ANPC_CLI).parent_path() / "test-artifacts";
  const auto screenshot = artifacts / "report.png";
  const auto log = *dir_ / "browser.log";
  const std::string command = "cd '" + scripts.string() + "' && node check_report.mjs '" +
                              (out() / "report.html").string() + "' '" + screenshot.string() +
                              "' >'" + log.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  const std::string output = anpc_test::read_text(log);
  EXPECT_EQ(status, 0) << output;
  EXPECT_EQ(output.find("FAIL"), std::string::npos) << output;
  EXPECT_NE(output.find("the slider moves the robot"), std::string::npos) << output;
  EXPECT_TRUE(std::filesystem::exists(screenshot)) << output;
}

}  // namespace
