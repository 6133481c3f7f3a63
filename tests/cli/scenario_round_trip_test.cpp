// Every command's DIR/scenario.yaml is the resolved scenario with its controller section:
// `anpc track --scenario DIR/scenario.yaml` repeats the run bit for bit (the trajectory without
// its wall-clock column), for the four paper cases and for a scenario that sets every key, and
// the rerun's scenario.yaml is the same file.
#include <gtest/gtest.h>

#include <string>

#include "anpc_test/cli_runner.hpp"

namespace {

void expect_round_trip(const std::string& args) {
  anpc_test::TempDir dir;
  const auto first = dir / "first";
  const auto second = dir / "second";
  const anpc_test::CliResult a =
      anpc_test::run_cli("track " + args + " --no-plots --out '" + first.string() + "'", dir);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_TRUE(std::filesystem::exists(first / "scenario.yaml"));
  const anpc_test::CliResult b =
      anpc_test::run_cli("track --scenario '" + (first / "scenario.yaml").string() +
                             "' --no-plots --out '" + second.string() + "'",
                         dir);
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const auto ta = anpc_test::trajectory_without_timing(first / "trajectory.csv");
  const auto tb = anpc_test::trajectory_without_timing(second / "trajectory.csv");
  ASSERT_GT(ta.size(), 2u);
  EXPECT_EQ(ta, tb) << args;
  EXPECT_EQ(anpc_test::read_text(first / "scenario.yaml"),
            anpc_test::read_text(second / "scenario.yaml"));
  auto metrics = [](const std::filesystem::path& p) {
    nlohmann::json m = anpc_test::read_json(p);
    m.erase("compute_time_us");
    return m;
  };
  EXPECT_EQ(metrics(first / "metrics.json"), metrics(second / "metrics.json"));
}

TEST(ScenarioRoundTrip, PaperLemniscateN1) {
  expect_round_trip("--scenario configs/lemniscate.yaml -N 1");
}
TEST(ScenarioRoundTrip, PaperLemniscateN5) {
  expect_round_trip("--scenario configs/lemniscate.yaml -N 5");
}
TEST(ScenarioRoundTrip, PaperSquareN1) { expect_round_trip("--scenario configs/square.yaml -N 1"); }
TEST(ScenarioRoundTrip, PaperSquareN5) { expect_round_trip("--scenario configs/square.yaml -N 5"); }

TEST(ScenarioRoundTrip, EveryKey) { expect_round_trip("--scenario tests/cli/data/every_key.yaml"); }

TEST(ScenarioRoundTrip, FlagsOverTheFileAreRecorded) {
  // What the flags changed is in the record, so the file alone repeats the run.
  expect_round_trip(
      "--scenario configs/square.yaml --seed 4 --duration 20 --ts 0.4 --q 30 --r-rate 0.5 "
      "--max-speed inf --predictor nominal");
}

TEST(ScenarioRoundTrip, FlagsAtTheEndsOfTheirRanges) {
  // A flag and its scenario key share one range: what the flag accepts, the file reads back.
  expect_round_trip(
      "--ts 1e-4 --duration 0.02 --transient 0 --predictor nominal --feedforward model-inverse");
  expect_round_trip("--duration 2 --transient 1e6 --controller kanayama");
}

}  // namespace
