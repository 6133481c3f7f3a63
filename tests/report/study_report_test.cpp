// `anpc study` on a small suite, then its report.html in headless Chromium
// (tests/support/anpc_test/browser.hpp): the summary table has a row per (scenario, controller),
// the box plot and the heat map are inlined and drawn, no console errors, no network.
#include <gtest/gtest.h>

#include "anpc_test/browser.hpp"
#include "anpc_test/cli_runner.hpp"

namespace {
using anpc_test::run_cli;
using anpc_test::TempDir;

TEST(StudyReport, HasTheSummaryAndTheFiguresAndWorksInChromium) {
  TempDir dir;
  dir.write("suite.yaml", R"(base: lemniscate
scenario: {duration_s: 12}
seeds: 1-3
controllers: [kanayama, linear-mpc]
variations:
  - name: clean
  - name: delayed
    scenario: {duration_s: 12, sensor: {delay_samples: 1}}
)");
  const auto out = dir / "study";
  const auto r = run_cli(
      "study --suite '" + (dir / "suite.yaml").string() + "' --out '" + out.string() + "'", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* name : {"study_position_rms", "study_median_heat_map"}) {
    for (const char* kind : {".svg", ".png"}) {
      const auto file = out / "figures" / (std::string(name) + kind);
      ASSERT_TRUE(std::filesystem::exists(file)) << file;
      EXPECT_GT(std::filesystem::file_size(file), 1000u) << file;
    }
  }
  const std::string html = anpc_test::read_text(out / "report.html");
  EXPECT_NE(html.find("id=\"fig-study_position_rms\""), std::string::npos);
  EXPECT_NE(html.find("id=\"fig-study_median_heat_map\""), std::string::npos);
  const std::string output =
      anpc_test::check_report_in_chromium(out / "report.html", "study-report.png", dir, "summary");
  EXPECT_NE(output.find("table summary: 4 rows"), std::string::npos) << output;
  EXPECT_NE(output.find("figure study_position_rms"), std::string::npos) << output;
}

}  // namespace
