// `anpc sweep` and `anpc plot`: the grid's rows are the runs `anpc track` makes with the same
// settings and seed; run.json records the grid; plot redraws the figures of sweep, track and
// identify folders; bad input writes nothing.
#include <gtest/gtest.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "anpc/sim/metric_table.hpp"
#include "anpc_test/cli_runner.hpp"
#include "io/table.hpp"
#include "tool/sweep.hpp"

namespace {
using anpc_test::read_json;
using anpc_test::run_cli;
using anpc_test::TempDir;
using nlohmann::json;

TEST(Sweep, RowsAreTheNumbersOfTrackForTheSameSettingsAndSeed) {
  TempDir dir;
  const auto sweep = dir / "sweep";
  auto r = run_cli("sweep --scenario square --q 100 --r 0.1 --horizon 1,5 --seeds 1,2 --out '" +
                       sweep.string() + "'",
                   dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json record = read_json(sweep / "run.json");
  EXPECT_EQ(record["command"], "sweep");
  EXPECT_EQ(record["grid"]["q"], json({100.0}));
  EXPECT_EQ(record["grid"]["seeds"], json({1, 2}));
  EXPECT_EQ(record["grid"]["horizon"], json({1, 5}));

  const auto table = anpc::io::Table::read(sweep / "sweep.csv");
  ASSERT_EQ(table.rows(), 4u);
  const auto q = table.numbers("q"), n = table.numbers("N"), seed = table.numbers("seed");
  std::size_t row = table.rows();
  for (std::size_t i = 0; i < table.rows(); ++i) {
    if (q[i] == 100 && n[i] == 5 && seed[i] == 2) row = i;
  }
  ASSERT_LT(row, table.rows());

  const auto track = dir / "track";
  r = run_cli("track --scenario square --q 100 --r 0.1 --horizon 5 --seed 2 --no-plots --out '" +
                  track.string() + "'",
              dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json m = read_json(track / "metrics.json");
  // Every figure of the metrics table but the wall times, as metrics.json has it.
  for (const auto& c : anpc::sim::metric_columns()) {
    const double v = table.numbers(std::string(c.name))[row];
    const json& expected = m.at(json::json_pointer(std::string(c.json_pointer)));
    if (c.name.starts_with("step_us_")) continue;
    if (expected.is_null()) {
      EXPECT_TRUE(std::isnan(v)) << c.name;  // not lost: no loss time or reason
    } else {
      EXPECT_EQ(v, expected.get<double>()) << c.name;
    }
  }
  // Different seeds are different runs.
  EXPECT_NE(table.numbers("mse_x")[0], table.numbers("mse_x")[2]);

  // plot redraws the sweep's figures (fig. 10) and the track run's, with its report.
  for (const auto& f : {"sweep_mse_vs_q.svg", "sweep_mse_vs_r.png"}) {
    ASSERT_TRUE(std::filesystem::exists(sweep / "figures" / f)) << f;
    std::filesystem::remove(sweep / "figures" / f);
  }
  r = run_cli("plot '" + sweep.string() + "'", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(sweep / "figures/sweep_mse_vs_q.svg"));
  EXPECT_TRUE(std::filesystem::exists(sweep / "figures/sweep_mse_vs_r.png"));
  r = run_cli("plot '" + track.string() + "'", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(track / "figures/path.svg"));
  const std::string html = anpc_test::read_text(track / "report.html");
  EXPECT_NE(html.find("id=\"slider-square-n5\""), std::string::npos);
  EXPECT_NE(html.find("id=\"robot-square-n5\""), std::string::npos);
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
}

TEST(Plot, RedrawsTheFiguresOfAnIdentifyRun) {
  TempDir dir;
  const auto out = dir / "id";
  auto r =
      run_cli("identify --samples 200 --validation-samples 200 --out '" + out.string() + "'", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_cli("plot '" + out.string() + "'", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f :
       {"fig07_prbs_excitation", "fig08_identifier_series_parallel", "fig09_identifier_parallel"}) {
    for (const char* ext : {".svg", ".png"}) {
      const auto file = out / "figures" / (std::string(f) + ext);
      ASSERT_TRUE(std::filesystem::exists(file)) << file;
      EXPECT_GT(std::filesystem::file_size(file), 1000u) << file;
    }
  }
  // A run folder of another command is refused with exit code 2.
  std::filesystem::create_directories(dir / "other");
  dir.write("other/run.json", "{\"command\": \"simulate\"}");
  r = run_cli("plot '" + (dir / "other").string() + "'", dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("simulate"), std::string::npos) << r.err;
}

TEST(Sweep, BadInputExitsWithCode2AndWritesNothing) {
  TempDir dir;
  const auto out = dir / "never";
  for (const std::string args : {"--q 1,x", "--r -1", "--horizon 0", "--seeds a", "--q ''"}) {
    const auto r = run_cli("sweep " + args + " --out '" + out.string() + "'", dir);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  }
  for (const std::string& args : {"'" + (dir / "missing").string() + "'", std::string("''")}) {
    const auto r = run_cli("plot " + args, dir);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_FALSE(r.signaled);
  }
}

}  // namespace

namespace {
anpc::tool::SweepRow sweep_row(double q, double r, double mse) {
  anpc::tool::SweepRow row;
  row.scenario = "lemniscate";
  row.q = q;
  row.r = r;
  row.horizon = 5;
  row.seed = 1;
  row.metrics.mse = anpc::Pose(mse / 2, mse / 2, 0.0);
  return row;
}

// Fig. 10's curves of R that the MSE hardly separates lie on top of each other: a lower panel
// draws each one's difference from their mean. Curves apart need none.
TEST(Sweep, CurvesOnTopOfEachOtherGetAPanelOfTheirDifferences) {
  std::vector<anpc::tool::SweepRow> rows;
  for (const double q : {1.0, 10.0, 100.0}) {
    rows.push_back(sweep_row(q, 0.1, 1e-2 / q));
    rows.push_back(sweep_row(q, 10.0, 1.01e-2 / q));
  }
  const auto figures = anpc::tool::sweep_figures(rows);
  const auto by_name = [&](const std::string& name) {
    for (const auto& f : figures)
      if (f.name == name) return f;
    ADD_FAILURE() << name;
    return anpc::plot::Figure{};
  };
  const anpc::plot::Figure against_q = by_name("sweep_mse_vs_q");
  EXPECT_EQ(against_q.y_label, "log10 (MSE e_x + MSE e_y) [MSE in m^2]");
  ASSERT_EQ(against_q.lower_panel_y_labels.size(), 1U);
  ASSERT_EQ(against_q.series.size(), 4U);
  const anpc::plot::Series& r10 = against_q.series[3];
  EXPECT_EQ(r10.panel, 1);
  EXPECT_EQ(r10.title, "");
  EXPECT_EQ(r10.colour, 2);  // the colour of R = 10's curve above
  ASSERT_EQ(r10.y.size(), 3U);
  EXPECT_NEAR(r10.y[0], 100.0 * (1.01 / 1.005 - 1.0), 1e-9);
  // Against R the curves of Q are decades apart.
  EXPECT_TRUE(by_name("sweep_mse_vs_r").lower_panel_y_labels.empty());
}
}  // namespace
