#pragma once
// A report.html in headless Chromium through tests/report/check_report.mjs (playwright-core from
// tests/report/node_modules, which scripts/install-deps.sh installs): no console errors, no
// network, every figure present and drawn, each animation working, and each table named in
// `tables` with rows. The screenshot goes to BUILD/test-artifacts/SCREENSHOT.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "anpc_test/cli_runner.hpp"

namespace anpc_test {

/// Runs the checks and returns their output (one line per check) for further expectations.
inline std::string check_report_in_chromium(const std::filesystem::path& report_html,
                                            const std::string& screenshot_name,
                                            const TempDir& scratch,
                                            const std::string& tables = "") {
  const std::filesystem::path scripts = std::filesystem::path(ANPC_SOURCE_DIR) / "tests/report";
  EXPECT_TRUE(std::filesystem::exists(scripts / "node_modules/playwright-core"))
      << "playwright-core is missing: run scripts/install-deps.sh (npm ci in tests/report)";
  const auto artifacts = std::filesystem::path(ANPC_CLI).parent_path() / "test-artifacts";
  const auto screenshot = artifacts / screenshot_name;
  const auto log = scratch / (screenshot_name + ".log");
  const std::string command = "cd '" + scripts.string() + "' && node check_report.mjs '" +
                              report_html.string() + "' '" + screenshot.string() + "' '" + tables +
                              "' >'" + log.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  const std::string output = read_text(log);
  EXPECT_EQ(status, 0) << output;
  EXPECT_EQ(output.find("FAIL"), std::string::npos) << output;
  EXPECT_TRUE(std::filesystem::exists(screenshot)) << output;
  return output;
}

}  // namespace anpc_test
