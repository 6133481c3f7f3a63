// Failures that cannot pass for success, end to end: a run that loses the robot exits `track`
// with code 3 and its outputs stop at the sample where it did; the bound is a scenario setting;
// a run whose optimiser stops on its iteration limit says so; `sweep` and `compare` name the
// lost runs in their tables and summaries. Every run here uses the nominal predictor and the
// model-inverse feedforward (no network to train), except compare's neural row, whose identifier
// trains on a robot too weak to move much.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "anpc/sim/closed_loop.hpp"
#include "anpc_test/cli_runner.hpp"
#include "io/table.hpp"

namespace {
using anpc_test::read_csv;
using anpc_test::read_json;
using anpc_test::run_cli;
using anpc_test::Table;
using anpc_test::TempDir;
using nlohmann::json;

constexpr const char* kFastController = " --predictor nominal --feedforward model-inverse";

// The paper's lemniscate on a robot whose wheels give at most 0.1 mN m: it cannot follow, and
// its position error passes the default bound of 1 m at t = 3.5 s. (Its horizon is the 5 samples
// given: lengthened to its torque limits, the horizon keeps it within the bound.)
constexpr const char* kWeakRobot =
    "name: weak\n"
    "trajectory: lemniscate\n"
    "torque_limits:\n"
    "  right_Nm: 0.0001\n"
    "  left_Nm: 0.0001\n"
    "controller:\n"
    "  horizon_to_limits: false\n";

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

int lines_starting_with(const std::string& text, const std::string& prefix) {
  int n = 0;
  for (const auto& line : lines_of(text)) n += line.rfind(prefix, 0) == 0 ? 1 : 0;
  return n;
}

double position_error(const std::map<std::string, double>& row) {
  return std::hypot(row.at("e_x"), row.at("e_y"));
}

std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

std::string track(const std::filesystem::path& scenario, const std::filesystem::path& out,
                  const std::string& extra = "") {
  return "track --scenario " + quoted(scenario) + kFastController + extra + " --no-plots --out " +
         quoted(out);
}

TEST(HonestFailure, ATrackThatLosesTheRobotExitsWith3AndItsOutputsStopThere) {
  TempDir dir;
  dir.write("weak.yaml", kWeakRobot);
  const auto out = dir / "out";
  const auto r = run_cli(track(dir / "weak.yaml", out), dir);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_FALSE(r.signaled);
  EXPECT_EQ(lines_starting_with(r.err, "anpc: tracking lost: the position error"), 1) << r.err;
  EXPECT_NE(r.err.find("passed the bound of 1 m"), std::string::npos) << r.err;
  // The cause it can see, with the setting to change.
  EXPECT_NE(r.err.find("the torques were at their limits on "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(torque_limits)"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("LOST at t = "), std::string::npos) << r.out;

  // Everything was written, up to the sample where the robot was lost.
  ASSERT_TRUE(std::filesystem::exists(out / "run.json"));
  const json m = read_json(out / "metrics.json");
  const Table t = read_csv(out / "trajectory.csv");
  ASSERT_FALSE(t.rows.empty());
  ASSERT_TRUE(m["tracking_lost_at_s"].is_number()) << m["tracking_lost_at_s"];
  EXPECT_EQ(m["tracking_lost_at_s"].get<double>(), t.rows.back().at("t"));
  EXPECT_EQ(m["tracking_lost_reason"], "position_error");
  EXPECT_NE(m["tracking_lost"].get<std::string>().find("passed the bound of 1 m"),
            std::string::npos)
      << m["tracking_lost"];
  EXPECT_EQ(m["samples"].get<int>(), static_cast<int>(t.rows.size()));
  // Far short of the lemniscate's 50 s (101 samples).
  EXPECT_LT(t.rows.size(), 101u);
  // Lost before the transient (10 s): no figure after it, not a perfect one.
  ASSERT_LT(m["tracking_lost_at_s"].get<double>(), 10.0);
  for (const char* axis : {"x", "y", "theta"}) {
    EXPECT_TRUE(m["rms_after_transient"][axis].is_null()) << axis;
    EXPECT_TRUE(m["max_abs_error_after_transient"][axis].is_null()) << axis;
  }
  EXPECT_TRUE(m["max_position_error_between_samples"].is_null());
  // run.json records the loss, and the report redrawn from the folder warns at the top.
  const json record = read_json(out / "run.json");
  EXPECT_EQ(record["lost"]["t_s"], m["tracking_lost_at_s"]);
  EXPECT_EQ(record["lost"]["reason"], "position_error");
  const auto plotted = run_cli("plot '" + out.string() + "'", dir);
  ASSERT_EQ(plotted.exit_code, 0) << plotted.err;  // make test installs gnuplot
  const std::string html = anpc_test::read_text(out / "report.html");
  EXPECT_NE(html.find("class=\"warning\" id=\"lost-"), std::string::npos);
  EXPECT_NE(html.find("<strong>lost at"), std::string::npos);

  // The run stops at the first sample whose position error passes the bound.
  EXPECT_GT(position_error(t.rows.back()), 1.0);
  for (std::size_t k = 0; k + 1 < t.rows.size(); ++k) {
    EXPECT_LE(position_error(t.rows[k]), 1.0) << "row " << k;
  }
}

TEST(HonestFailure, TheBoundIsASettingOfTheScenario) {
  TempDir dir;
  dir.write("weak.yaml", kWeakRobot);
  dir.write("wider.yaml", std::string(kWeakRobot) + "lost_position_error_m: 1.5\n");
  dir.write("huge.yaml", std::string(kWeakRobot) + "lost_position_error_m: 1e9\n");

  // A wider bound stops the run later, and says which bound it passed.
  auto r = run_cli(track(dir / "weak.yaml", dir / "weak"), dir);
  ASSERT_EQ(r.exit_code, 3) << r.err;
  r = run_cli(track(dir / "wider.yaml", dir / "wider"), dir);
  ASSERT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("passed the bound of 1.5 m"), std::string::npos) << r.err;
  const json weak = read_json(dir / "weak" / "metrics.json");
  const json wider = read_json(dir / "wider" / "metrics.json");
  EXPECT_GT(wider["tracking_lost_at_s"].get<double>(), weak["tracking_lost_at_s"].get<double>());
  const Table wider_rows = read_csv(dir / "wider" / "trajectory.csv");
  EXPECT_GT(position_error(wider_rows.rows.back()), 1.5);
  EXPECT_EQ(read_json(dir / "wider" / "run.json")["scenario"]["lost_position_error_m"], 1.5);

  // A bound the robot never reaches: the run goes to its end, however badly it tracks.
  r = run_cli(track(dir / "huge.yaml", dir / "huge"), dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("tracking lost"), std::string::npos) << r.err;
  const json huge = read_json(dir / "huge" / "metrics.json");
  EXPECT_TRUE(huge["tracking_lost_at_s"].is_null());
  EXPECT_TRUE(huge["tracking_lost_reason"].is_null());
  EXPECT_EQ(huge["samples"], 101);
  EXPECT_EQ(read_csv(dir / "huge" / "trajectory.csv").rows.size(), 101u);
}

// closed_loop.hpp: "The run stops as lost when the position error passes this [m] (infinity:
// never)"; the scenario file must be able to say infinity.
TEST(HonestFailure, AnInfiniteBoundNeverLosesTheRobot) {
  TempDir dir;
  dir.write("never.yaml", std::string(kWeakRobot) + "lost_position_error_m: .inf\n");
  const auto r = run_cli(track(dir / "never.yaml", dir / "out"), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json m = read_json(dir / "out" / "metrics.json");
  EXPECT_TRUE(m["tracking_lost_at_s"].is_null());
  EXPECT_EQ(m["samples"], 101);
  // The record writes an infinite bound as null, as it does infinite torque limits.
  EXPECT_TRUE(read_json(dir / "out" / "run.json")["scenario"]["lost_position_error_m"].is_null());
}

TEST(HonestFailure, ABoundThatIsNotPositiveIsBadInputAndWritesNothing) {
  TempDir dir;
  for (const char* bound : {"-1", "0", "far"}) {
    dir.write("bad.yaml", std::string(kWeakRobot) + "lost_position_error_m: " + bound + "\n");
    const auto out = dir / "never";
    const auto r = run_cli(track(dir / "bad.yaml", out), dir);
    EXPECT_EQ(r.exit_code, 2) << bound << "\n" << r.err;
    EXPECT_FALSE(r.signaled);
    EXPECT_NE(r.err.find("lost_position_error_m"), std::string::npos) << r.err;
    EXPECT_EQ(lines_of(r.err).size(), 1u) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << bound;
  }
}

TEST(HonestFailure, StepsOnTheIterationLimitAreAWarning) {
  TempDir dir;
  const std::string base =
      "track --trajectory lemniscate" + std::string(kFastController) + " --no-plots --out ";
  // Two Gauss-Newton iterations a step: the robot still follows, but no step converges.
  const auto limited = run_cli(base + quoted(dir / "limited") + " --max-iterations 2", dir);
  ASSERT_EQ(limited.exit_code, 0) << limited.err;
  EXPECT_NE(limited.err.find("steps stopped on the optimiser's iteration limit"), std::string::npos)
      << limited.err;
  const json m = read_json(dir / "limited" / "metrics.json");
  const int at_limit = m["status_counts"]["max_iterations"].get<int>();
  EXPECT_GT(at_limit, m["samples"].get<int>() / 5);
  EXPECT_DOUBLE_EQ(m["max_iterations_fraction"].get<double>(),
                   at_limit / m["samples"].get<double>());
  // The warning names the run and the count.
  EXPECT_EQ(lines_starting_with(limited.err, "warning: lemniscate: " + std::to_string(at_limit) +
                                                 " of " + std::to_string(m["samples"].get<int>()) +
                                                 " steps stopped"),
            1)
      << limited.err;

  const auto normal = run_cli(base + quoted(dir / "normal"), dir);
  ASSERT_EQ(normal.exit_code, 0) << normal.err;
  EXPECT_EQ(normal.err.find("iteration limit"), std::string::npos) << normal.err;
  const json n = read_json(dir / "normal" / "metrics.json");
  EXPECT_LE(n["max_iterations_fraction"].get<double>(), 0.2);
}

TEST(HonestFailure, ASweepNamesTheRunThatLostTheRobot) {
  TempDir dir;
  dir.write("weak.yaml", kWeakRobot);
  const auto sweep = dir / "sweep";
  const auto r = run_cli("sweep --scenario " + quoted(dir / "weak.yaml") + kFastController +
                             " --q 100 --r 0.1 --no-plots --out " + quoted(sweep),
                         dir);
  // A sweep surveys: a lost run is a row of its table, not a failure of the command.
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("LOST at"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 of 1 runs lost the robot"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("every run tracked to its end"), std::string::npos) << r.out;

  const auto table = anpc::io::Table::read(sweep / "sweep.csv");
  ASSERT_EQ(table.rows(), 1u);
  const double lost_at = table.numbers("tracking_lost_at_s")[0];
  ASSERT_TRUE(std::isfinite(lost_at));
  EXPECT_EQ(table.numbers("tracking_lost_reason")[0],
            static_cast<double>(anpc::sim::LossReason::PositionError));

  // The same run as `track` makes it with the same settings.
  const auto t = run_cli(track(dir / "weak.yaml", dir / "track", " --q 100 --r 0.1"), dir);
  ASSERT_EQ(t.exit_code, 3) << t.err;
  const json m = read_json(dir / "track" / "metrics.json");
  EXPECT_EQ(lost_at, m["tracking_lost_at_s"].get<double>());
  EXPECT_EQ(table.numbers("samples")[0], m["samples"].get<double>());
  EXPECT_EQ(table.numbers("mse_y")[0], m["mse"]["y"].get<double>());
}

TEST(HonestFailure, CompareMarksTheLostRowsAndCountsThem) {
  TempDir dir;
  // compare runs anpc with the neural predictor too; with the model-inverse feedforward only
  // its identifier trains, not a feedforward network.
  dir.write("weak.yaml", std::string(kWeakRobot) + "  feedforward: model-inverse\n");
  const auto out = dir / "compare";
  const auto r = run_cli(
      "compare --scenario " + quoted(dir / "weak.yaml") + " --no-plots --out " + quoted(out), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("runs lost the robot"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("tracked to its end"), std::string::npos) << r.out;

  const std::string md = anpc_test::read_text(out / "compare.md");
  int lost_rows = 0;
  std::string nominal_row;
  for (const auto& line : lines_of(md)) {
    if (line.find("**lost at") != std::string::npos) ++lost_rows;
    if (line.find("| anpc (nominal model) |") != std::string::npos) nominal_row = line;
  }
  EXPECT_GE(lost_rows, 1) << md;
  const auto summary = std::to_string(lost_rows) + " of 4 runs lost the robot";
  EXPECT_NE(r.out.find(summary), std::string::npos) << summary << "\n" << r.out;

  // The nominal anpc row is the run `track` makes with the same controller.
  const auto t = run_cli(track(dir / "weak.yaml", dir / "track"), dir);
  ASSERT_EQ(t.exit_code, 3) << t.err;
  const double lost_at = read_json(dir / "track" / "metrics.json")["tracking_lost_at_s"];
  std::ostringstream cell;
  cell << "**lost at " << lost_at << " s**";
  EXPECT_NE(nominal_row.find(cell.str()), std::string::npos) << cell.str() << "\n" << nominal_row;
  const auto csv = anpc::io::Table::read(out / "compare.csv");
  const auto labels = csv.text("controller");
  const auto lost = csv.numbers("tracking_lost_at_s");
  bool found = false;
  for (std::size_t i = 0; i < csv.rows(); ++i) {
    if (labels[i] != "anpc (nominal model)") continue;
    found = true;
    EXPECT_EQ(lost[i], lost_at);
  }
  EXPECT_TRUE(found);
}

}  // namespace

namespace {
// The README lists the paper's gradient-descent optimisers (eqs. 55-58) with the tuned cost as
// losing the robot on the lemniscate: exit 3, at 3 s (paper) and 38 s (gradient).
TEST(HonestFailure, ThePapersOptimisersLoseTheLemniscateAsTheReadmeSays) {
  TempDir dir;
  const std::string readme =
      anpc_test::read_text(std::filesystem::path(ANPC_SOURCE_DIR) / "README.md");
  EXPECT_NE(readme.find("both lose the robot (exit 3, at 3 s and 38 s on the lemniscate)"),
            std::string::npos);
  for (const auto& [optimizer, lost_at] : {std::pair{"paper", 3.0}, std::pair{"gradient", 38.0}}) {
    const auto out = dir / optimizer;
    const auto r = run_cli(
        std::string("track --optimizer ") + optimizer + " --no-plots --out " + quoted(out), dir);
    EXPECT_EQ(r.exit_code, 3) << optimizer << "\n" << r.err;
    EXPECT_EQ(read_json(out / "metrics.json")["tracking_lost_at_s"].get<double>(), lost_at)
        << optimizer;
  }
}
}  // namespace
