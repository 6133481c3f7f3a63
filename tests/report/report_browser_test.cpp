// `anpc reproduce` end to end, then its report.html in headless Chromium
// (tests/support/anpc_test/browser.hpp): no console errors, every figure present and non-empty,
// each robot moves with its time slider. One reproduce run serves every check.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "anpc_test/browser.hpp"
#include "anpc_test/cli_runner.hpp"

namespace {
using anpc_test::read_json;
using anpc_test::run_cli;
using anpc_test::TempDir;
using nlohmann::json;

void check_figures_and_results(const std::filesystem::path& out) {
  const json results = read_json(out / "results.json");
  std::set<std::string> names;
  for (const auto& f : results["figures"]) {
    names.insert(f["name"].get<std::string>().substr(0, 6));
    for (const char* kind : {"svg", "png"}) {
      const auto file = out / f[kind].get<std::string>();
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
  EXPECT_TRUE(std::filesystem::exists(out / "report.html"));
}

void check_cases_against_runs(const std::filesystem::path& out, const TempDir& dir) {
  const json results = read_json(out / "results.json");
  // The lemniscate at N = 5 is what `anpc track` gives for the same settings and seed.
  const auto track = dir / "track";
  const auto r = run_cli(
      "track --scenario lemniscate --horizon 5 --seed 1 --no-plots --out '" + track.string() + "'",
      dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json tracked = read_json(track / "metrics.json");
  bool compared = false;
  for (const auto& c : results["cases"]) {
    if (c["scenario"] != "lemniscate" || c["horizon"] != 5) continue;
    EXPECT_EQ(c["mse"], tracked["mse"]);
    EXPECT_EQ(c["rms_after_transient"], tracked["rms_after_transient"]);
    EXPECT_EQ(c["control_effort"], tracked["control_effort"]);
    compared = true;
  }
  EXPECT_TRUE(compared);
  for (const auto& c : results["cases"]) {
    const std::string id =
        c["scenario"].get<std::string>() + "-n" + std::to_string(c["horizon"].get<int>());
    const json metrics = read_json(out / "runs" / id / "metrics.json");
    EXPECT_EQ(metrics["mse"], c["mse"]) << id;
    EXPECT_EQ(metrics["control_effort"], c["control_effort"]) << id;
    EXPECT_EQ(read_json(out / "runs" / id / "run.json")["command"], "track");
  }
}

// ctest runs each TEST in its own process: one TEST, so that one reproduce run serves every check.
TEST(Reproduce, WritesEveryFigureAndTheResultsAndTheReportWorksInChromium) {
  TempDir dir;
  const auto out = dir / "reproduce";
  const auto result =
      run_cli("reproduce --q 10,100 --r 0.1,1 --out '" + out.string() + "' </dev/null", dir);
  ASSERT_EQ(result.exit_code, 0) << result.err;
  // Without a terminal: plain lines, one at the start and one at the end of each stage.
  EXPECT_NE(result.err.find("[5/5] report: done"), std::string::npos) << result.err;
  EXPECT_EQ(result.err.find('\r'), std::string::npos);
  {
    SCOPED_TRACE("figures and results.json");
    check_figures_and_results(out);
  }
  {
    SCOPED_TRACE("cases against anpc track and their run folders");
    check_cases_against_runs(out, dir);
  }
  {
    SCOPED_TRACE("report.html in Chromium");
    const std::string output =
        anpc_test::check_report_in_chromium(out / "report.html", "report.png", dir);
    EXPECT_NE(output.find("the slider moves the robot"), std::string::npos) << output;
  }
}

}  // namespace
