// `anpc study` end to end on a small suite (fast controllers: the nominal predictor with the
// model-inverse feedforward, Kanayama, linear MPC): the rows are the runs `anpc track` gives for
// the same scenario and seed, the shards merge into the files one run writes, the summary's
// statistics and winners follow their definitions, a lost run is loud, and a bad suite is one
// line on stderr with exit code 2.
#include "tool/study.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "anpc/sim/metric_table.hpp"
#include "anpc_test/cli_runner.hpp"
#include "io/error.hpp"

namespace {
using anpc_test::read_json;
using anpc_test::read_text;
using anpc_test::run_cli;
using anpc_test::TempDir;

// A CSV file as text cells by column name.
std::vector<std::map<std::string, std::string>> cells(const std::filesystem::path& p) {
  std::istringstream in(read_text(p));
  std::string line, cell;
  std::getline(in, line);
  std::vector<std::string> header;
  std::istringstream h(line);
  while (std::getline(h, cell, ',')) header.push_back(cell);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::istringstream r(line);
    std::map<std::string, std::string> row;
    for (const auto& name : header) {
      std::getline(r, cell, ',');
      row[name] = cell;
    }
    rows.push_back(row);
  }
  return rows;
}

// study.csv without the wall-clock columns (the last ones, MetricColumn::wall_clock): what two
// runs of the same suite share bit for bit.
std::string without_timing(const std::filesystem::path& p) {
  const auto columns = anpc::sim::metric_columns();
  const auto timing =
      std::count_if(columns.begin(), columns.end(), [](const auto& c) { return c.wall_clock; });
  EXPECT_TRUE(columns.back().wall_clock);  // they come last
  std::istringstream in(read_text(p));
  std::string line, out;
  while (std::getline(in, line)) {
    std::size_t end = line.size();
    for (long k = 0; k < timing; ++k) end = line.rfind(',', end - 1);
    out += line.substr(0, end) + "\n";
  }
  return out;
}

constexpr const char* kSuite = R"(name: small
base: lemniscate
scenario: {duration_s: 12}
seeds: [3, 4]
controllers:
  - {name: fast, like: anpc-nominal, controller: {feedforward: model-inverse}}
  - kanayama
  - linear-mpc
variations:
  - name: clean
  - name: noisy
    scenario: {duration_s: 12, sensor: {noise_std_position_m: 0.01}}
  - name: square
    base: square
    scenario: {duration_s: 12}
)";

class Study : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    dir_->write("suite.yaml", kSuite);
    const auto r = run_cli(
        "study --suite " + (*dir_ / "suite.yaml").string() + " --out " + (*dir_ / "all").string(),
        *dir_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static TempDir* dir_;
};
TempDir* Study::dir_ = nullptr;

TEST_F(Study, OneRowPerRunWithTheDocumentedColumns) {
  const auto rows = cells(*dir_ / "all" / "study.csv");
  ASSERT_EQ(rows.size(), 3u * 3u * 2u);
  // The run's text, then every figure of the metrics table.
  for (const char* column : {"scenario", "controller", "seed", "status"}) {
    EXPECT_TRUE(rows.front().count(column)) << column;
  }
  for (const auto& c : anpc::sim::metric_columns()) {
    EXPECT_TRUE(rows.front().count(std::string(c.name))) << c.name;
  }
  EXPECT_EQ(rows.front().size(), 4 + anpc::sim::metric_columns().size());
  // Variations, then controllers, then seeds.
  EXPECT_EQ(rows[0].at("scenario"), "clean");
  EXPECT_EQ(rows[0].at("controller"), "fast");
  EXPECT_EQ(rows[0].at("seed"), "3");
  EXPECT_EQ(rows[1].at("seed"), "4");
  EXPECT_EQ(rows[2].at("controller"), "kanayama");
  EXPECT_EQ(rows[17].at("scenario"), "square");
  EXPECT_EQ(rows[17].at("controller"), "linear-mpc");
  for (const auto& r : rows) {
    EXPECT_EQ(r.at("status"), "ok");
    EXPECT_EQ(r.at("tracking_lost_at_s"), "nan");
    EXPECT_EQ(r.at("samples"), "25");  // 12 s at 0.5 s
  }
  const auto record = read_json(*dir_ / "all" / "run.json");
  EXPECT_EQ(record["command"], "study");
  EXPECT_EQ(record["runs"], 18);
  EXPECT_EQ(record["suite"]["seeds"], nlohmann::json({3, 4}));
  EXPECT_EQ(record["suite"]["variations"].size(), 3u);
}

// A row is the run `anpc track` gives for the scenario file the study wrote and the row's seed.
TEST_F(Study, RowsAreTheRunsTrackGives) {
  const auto rows = cells(*dir_ / "all" / "study.csv");
  // clean/fast/4, noisy/kanayama/3, square/linear-mpc/4 (row = 6 variation + 2 controller + seed)
  for (const std::size_t i : {1u, 8u, 17u}) {
    const auto& row = rows[i];
    const std::filesystem::path file =
        *dir_ / "all" / "scenarios" / (row.at("scenario") + "." + row.at("controller") + ".yaml");
    ASSERT_TRUE(std::filesystem::exists(file)) << file;
    const std::filesystem::path out = *dir_ / ("track" + std::to_string(i));
    const auto r = run_cli("track --scenario " + file.string() + " --seed " + row.at("seed") +
                               " --no-plots --no-report --out " + out.string(),
                           *dir_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto m = read_json(out / "metrics.json");
    EXPECT_EQ(std::stod(row.at("mse_x")), m["mse"]["x"].get<double>()) << i;
    EXPECT_EQ(std::stod(row.at("mse_y")), m["mse"]["y"].get<double>()) << i;
    EXPECT_EQ(std::stod(row.at("mse_theta")), m["mse"]["theta"].get<double>()) << i;
  }
}

TEST_F(Study, ShardsMergeIntoTheFilesOneRunWrites) {
  const std::string suite = (*dir_ / "suite.yaml").string();
  auto shard = [](const char* k) { return (*dir_ / ("shard" + std::string(k))).string(); };
  for (const char* k : {"0", "1", "2"}) {
    const auto r = run_cli(
        "study --suite " + suite + " --shard " + k + "/3 --jobs 1 --out " + shard(k), *dir_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_FALSE(std::filesystem::exists(shard(k) + "/summary.csv"));
  }
  // Shard k holds the (variation, seed) groups g with g mod 3 = k: shard 1 has clean/seed 4 and
  // square/seed 3, with every controller.
  const auto one = cells(shard("1") + "/study.csv");
  ASSERT_EQ(one.size(), 6u);
  for (const auto& r : one) {
    EXPECT_TRUE((r.at("scenario") == "clean" && r.at("seed") == "4") ||
                (r.at("scenario") == "square" && r.at("seed") == "3"))
        << r.at("scenario") << " " << r.at("seed");
  }

  // Missing a shard: refused, naming what is missing, nothing written.
  const auto partial = run_cli(
      "merge --out " + (*dir_ / "bad").string() + " " + shard("0") + " " + shard("2"), *dir_);
  EXPECT_EQ(partial.exit_code, 2);
  EXPECT_EQ(partial.err, "anpc: merge: 2 of 3 shards given; missing: 1\n");
  EXPECT_FALSE(std::filesystem::exists(*dir_ / "bad" / "study.csv"));

  const auto r = run_cli("merge --out " + (*dir_ / "merged").string() + " " + shard("2") + " " +
                             shard("0") + " " + shard("1"),
                         *dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(without_timing(*dir_ / "merged" / "study.csv"),
            without_timing(*dir_ / "all" / "study.csv"));
  for (const char* file : {"summary.md", "summary.csv"}) {
    EXPECT_EQ(read_text(*dir_ / "merged" / file), read_text(*dir_ / "all" / file)) << file;
  }
  for (const auto& e : std::filesystem::directory_iterator(*dir_ / "all" / "scenarios")) {
    EXPECT_EQ(read_text(*dir_ / "merged" / "scenarios" / e.path().filename()), read_text(e.path()))
        << e.path();
  }
  EXPECT_TRUE(std::filesystem::exists(*dir_ / "merged" / "report.html"));
  EXPECT_EQ(read_json(*dir_ / "merged" / "run.json")["suite"],
            read_json(*dir_ / "all" / "run.json")["suite"]);

  // A shard of other seeds: refused.
  const auto other_dir = (*dir_ / "other").string();
  ASSERT_EQ(run_cli("study --suite " + suite + " --seeds 3-5 --shard 1/3 --out " + other_dir, *dir_)
                .exit_code,
            0);
  const auto other = run_cli("merge --out " + (*dir_ / "bad").string() + " " + shard("0") + " " +
                                 other_dir + " " + shard("2"),
                             *dir_);
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.err.find("the shard ran another suite or other seeds"), std::string::npos)
      << other.err;
}

// The summary from study.csv by the definitions: per (scenario, controller) the median, 90th
// percentile (linear between order statistics) and worst of |(rms_x, rms_y)|, one winner each.
TEST_F(Study, SummaryFollowsItsDefinitions) {
  const auto rows = cells(*dir_ / "all" / "study.csv");
  const auto summary = cells(*dir_ / "all" / "summary.csv");
  ASSERT_EQ(summary.size(), 9u);
  std::map<std::string, int> winners;
  for (const auto& s : summary) {
    std::vector<double> rms;
    for (const auto& r : rows) {
      if (r.at("scenario") != s.at("scenario") || r.at("controller") != s.at("controller")) {
        continue;
      }
      rms.push_back(std::hypot(std::stod(r.at("rms_after_x")), std::stod(r.at("rms_after_y"))));
    }
    ASSERT_EQ(rms.size(), 2u);
    const double lo = std::min(rms[0], rms[1]), hi = std::max(rms[0], rms[1]);
    EXPECT_DOUBLE_EQ(std::stod(s.at("median_position_rms_after_m")), 0.5 * (lo + hi));
    EXPECT_DOUBLE_EQ(std::stod(s.at("p90_position_rms_after_m")), lo + 0.9 * (hi - lo));
    EXPECT_EQ(std::stod(s.at("worst_position_rms_after_m")), hi);
    EXPECT_EQ(s.at("lost"), "0");
    winners[s.at("scenario")] += s.at("winner") == "1" ? 1 : 0;
  }
  for (const auto& [scenario, count] : winners) EXPECT_EQ(count, 1) << scenario;
}

TEST(StudySummary, LostRunsRankLastAndDecideTheWinner) {
  anpc::tool::Suite suite;
  suite.name = "s";
  suite.variations = {{"v", {}}};
  suite.controllers = {{"a", {}}, {"b", {}}};
  suite.seeds = {1, 2, 3, 4, 5};
  std::vector<anpc::tool::StudyRow> rows;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    anpc::tool::StudyRow a;
    a.scenario = "v";
    a.controller = "a";
    a.seed = seed;
    a.metrics.rms_after_transient = anpc::Pose(0.001 * static_cast<double>(seed), 0, 0);  // mm
    if (seed == 5) a.metrics.lost = anpc::sim::TrackingLoss{};  // one lost run
    anpc::tool::StudyRow b = a;
    b.controller = "b";
    b.metrics.rms_after_transient = anpc::Pose(0.01, 0, 0);  // 10 mm, never lost
    b.metrics.lost.reset();
    rows.push_back(a);
    rows.push_back(b);
  }
  const auto summary = anpc::tool::summarise(suite, anpc::tool::ordered_rows(suite, rows));
  ASSERT_EQ(summary.size(), 2u);
  EXPECT_EQ(summary[0].lost, 1);
  EXPECT_DOUBLE_EQ(summary[0].median_m, 0.003);
  EXPECT_EQ(summary[0].worst_m, std::numeric_limits<double>::infinity());
  EXPECT_EQ(summary[0].p90_m, std::numeric_limits<double>::infinity());  // between 4 mm and lost
  // b loses no run: it wins although a's median is smaller.
  EXPECT_FALSE(summary[0].winner);
  EXPECT_TRUE(summary[1].winner);
  EXPECT_NE(anpc::tool::summary_markdown(suite, summary).find("| v | **b** | 5 | 0 | **10.00** |"),
            std::string::npos);
}

TEST(StudyInput, SeedsAndShards) {
  using anpc::tool::parse_seeds;
  EXPECT_EQ(parse_seeds("1-3,9", "--seeds"), (std::vector<std::uint64_t>{1, 2, 3, 9}));
  EXPECT_EQ(parse_seeds("7", "--seeds"), (std::vector<std::uint64_t>{7}));
  for (const char* bad : {"", "1-", "3-1", "a", "1,,2", "1,1", "-2"}) {
    EXPECT_THROW((void)parse_seeds(bad, "--seeds"), anpc::io::InputError) << bad;
  }
  EXPECT_EQ(anpc::tool::parse_shard("2/5").index, 2);
  EXPECT_EQ(anpc::tool::parse_shard("2/5").count, 5);
  EXPECT_EQ(anpc::tool::parse_shard("0/1").index, 0);
  for (const char* bad : {"2/2", "-1/2", "1", "1/0", "a/b", "1/2/3"}) {
    EXPECT_THROW((void)anpc::tool::parse_shard(bad), anpc::io::InputError) << bad;
  }
}

// A run that loses the robot: status lost in its row, counted in the summary, exit code 3.
TEST(StudyLost, IsLoud) {
  TempDir dir;
  dir.write("suite.yaml", R"(base: lemniscate
scenario: {duration_s: 20, torque_limits: {right_Nm: 0.0001, left_Nm: 0.0001}}
seeds: [1]
controllers: [kanayama]
variations: [{name: weak}]
)");
  const auto r = run_cli(
      "study --suite " + (dir / "suite.yaml").string() + " --out " + (dir / "o").string(), dir);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("1 of 1 runs lost the robot"), std::string::npos) << r.err;
  const auto rows = cells(dir / "o" / "study.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].at("status"), "lost");
  EXPECT_NE(rows[0].at("tracking_lost_at_s"), "nan");
  EXPECT_EQ(cells(dir / "o" / "summary.csv")[0].at("lost"), "1");
  const std::string md = read_text(dir / "o" / "summary.md");
  EXPECT_NE(md.find("| lost |"), std::string::npos);
  // The reversals' window is said.
  EXPECT_NE(md.find("| reversals, whole runs |"), std::string::npos) << md;
  EXPECT_NE(md.find("the velocity reversals of the runs from their start, summed over the seeds"),
            std::string::npos)
      << md;
}

struct BadSuite {
  std::string name, text, message;  // message: after "anpc: {file}"
};

class BadSuites : public ::testing::TestWithParam<BadSuite> {};

TEST_P(BadSuites, OneLineExit2NothingWritten) {
  TempDir dir;
  dir.write("suite.yaml", GetParam().text);
  const std::string file = (dir / "suite.yaml").string();
  const auto r = run_cli("study --suite " + file + " --out " + (dir / "o").string(), dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "anpc: " + file + GetParam().message + "\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "o" / "study.csv"));
}

INSTANTIATE_TEST_SUITE_P(
    Study, BadSuites,
    ::testing::Values(
        BadSuite{"unknown_key", "seeds: [1]\nvariations: [{name: a}]\nvariation: []\n",
                 ": key 'variation': unknown key; expected one of: name, base, scenario, seeds, "
                 "controllers, variations (line 3)"},
        BadSuite{"no_seeds", "variations: [{name: a}]\n",
                 ": key 'seeds': expected the seeds, e.g. [1, 2, 3] or 1-5 (line 1)"},
        BadSuite{"twice", "seeds: [1]\nvariations: [{name: a}, {name: a}]\n",
                 ": key 'variations': expected different names, 'a' is there twice (line 2)"},
        BadSuite{"controller", "seeds: [1]\ncontrollers: [pid]\nvariations: [{name: a}]\n",
                 ": key 'controllers[0]': expected one of: anpc, anpc-adaptive, anpc-offline, "
                 "anpc-nominal, kanayama, linear-mpc, got 'pid' (line 2)"},
        BadSuite{"scenario_key", "seeds: [1]\nvariations: [{name: a, scenario: {sensr: {}}}]\n",
                 ": key 'variations[0].scenario.sensr': unknown key; expected one of: "
                 "sample_time_s, transient_s, lost_position_error_m, slip_threshold_mps, name, "
                 "duration_s, seed, trajectory, initial_pose, plant, disturbance, "
                 "torque_limits, sensor, events, excitation, "
                 "estimator, controller (line 2)"},
        BadSuite{"controller_in_variation",
                 "seeds: [1]\nvariations: [{name: a, scenario: {controller: {q: 1}}}]\n",
                 ": key 'variations[0].scenario.controller': a study's controllers are its "
                 "`controllers:` list (line 2)"}),
    [](const auto& param_info) { return param_info.param.name; });

}  // namespace
