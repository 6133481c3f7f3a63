// The edges a new user meets first, end to end: a numeric flag out of range or not a number, an
// unknown command, an output folder that cannot be written (each one line on stderr, exit 2,
// nothing written), a scenario file's run lasting one lap of its own trajectory, and the report
// `track` writes beside its figures, and a model file of another prediction step. The runs but
// the last use the nominal predictor and the model-inverse feedforward: no network to train.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "anpc_test/cli_runner.hpp"

namespace {
using anpc_test::run_cli;
using anpc_test::TempDir;

constexpr const char* kFastController = " --predictor nominal --feedforward model-inverse";

std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

int line_count(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

// Every entry of `dir`, recursively, except the runner's captured output.
std::vector<std::string> entries_of(const TempDir& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir.path())) {
    const std::string name = e.path().filename().string();
    if (name != ".stdout" && name != ".stderr") names.push_back(e.path().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

struct Refused {
  std::string name;
  std::string args;     // {D} stands for the scratch folder
  std::string message;  // the whole line on stderr after "anpc: ", {D} for the scratch folder
};

std::string with_dir(std::string text, const TempDir& dir) {
  for (auto at = text.find("{D}"); at != std::string::npos; at = text.find("{D}")) {
    text.replace(at, 3, dir.path().string());
  }
  return text;
}

class RefusedInput : public ::testing::TestWithParam<Refused> {};

// One line naming the problem, exit 2, and nothing written: the scratch folder holds afterwards
// exactly what it held before (a file named `file` that the cases use as a wrong --out).
TEST_P(RefusedInput, OneLineExit2NothingWritten) {
  TempDir dir;
  dir.write("file", "not a folder\n");
  std::filesystem::create_directories(dir / "run");
  dir.write("run/run.json", R"({"command": "track"})");
  dir.write("run/figures", "not a folder\n");
  const auto before = entries_of(dir);
  const auto r = run_cli(with_dir(GetParam().args, dir), dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(r.signaled);
  EXPECT_EQ(r.err, "anpc: " + with_dir(GetParam().message, dir) + "\n");
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(entries_of(dir), before);
  EXPECT_EQ(anpc_test::read_text(dir / "file"), "not a folder\n");
}

const std::string kHelp = " (see anpc --help)";
const std::string kCommands =
    "commands: simulate, identify, track, compare, sweep, study, merge, reproduce, plot" + kHelp;

INSTANTIATE_TEST_SUITE_P(
    NumericFlags, RefusedInput,
    ::testing::Values(Refused{"negative_ts", "track --ts -0.5 --out {D}/x",
                              "--ts: expected a number in [0.0001, 100], got -0.5" + kHelp},
                      Refused{"word_for_ts", "simulate --prbs --ts fast --out {D}/x",
                              "--ts: expected a number in [0.0001, 100], got 'fast'" + kHelp},
                      Refused{"infinite_ts", "track --ts inf --out {D}/x",
                              "--ts: expected a number in [0.0001, 100], got inf" + kHelp},
                      Refused{"negative_duration", "track --duration -3 --out {D}/x",
                              "--duration: expected a number in [0, 1e6], got -3" + kHelp},
                      Refused{"horizon_negative", "track -N -1 --out {D}/x",
                              "--horizon: expected an integer in [0, 50], got -1" + kHelp},
                      Refused{"fractional_horizon", "track --horizon 2.5 --out {D}/x",
                              "--horizon: expected an integer in [0, 50], got 2.5" + kHelp},
                      Refused{"sample_time_beyond_the_file_range", "track --ts 1000 --out {D}/x",
                              "--ts: expected a number in [0.0001, 100], got 1000" + kHelp},
                      Refused{"sample_time_below_the_file_range", "track --ts 5e-5 --out {D}/x",
                              "--ts: expected a number in [0.0001, 100], got 5e-5" + kHelp},
                      Refused{"duration_beyond_the_file_range", "track --duration 1e9 --out {D}/x",
                              "--duration: expected a number in [0, 1e6], got 1e9" + kHelp},
                      Refused{"sample_time_too_long_to_identify", "track --ts 50 --out {D}/x",
                              "a prediction step of 50 s leaves 10 samples in the 500 s of "
                              "identification data; the networks need 200 (a step of at most 2.5 "
                              "s): lower the sample time or prediction_step_s"},
                      Refused{"too_many_samples", "track --duration 1e6 --out {D}/x",
                              "a run of 1e+06 s at a sample time of 0.5 s is 2e+06 samples, more "
                              "than the 1000000 a run may have: shorten duration_s or lengthen "
                              "sample_time_s"},
                      Refused{"too_many_samples_simulated",
                              "simulate --prbs --ts 1e-4 --duration 200 --out {D}/x",
                              "a run of 200 s at a sample time of 0.0001 s is 2e+06 samples, more "
                              "than the 1000000 a run may have: shorten duration_s or lengthen "
                              "sample_time_s"},
                      Refused{"horizon_s_zero", "track --horizon-s 0 --out {D}/x",
                              "--horizon-s: expected a number > 0, got 0" + kHelp},
                      Refused{"prediction_step_not_a_multiple",
                              "track --ts 0.1 --prediction-step 0.25 --out {D}/x",
                              "predictive controller: prediction_step_s (0.25 s) must be a whole "
                              "multiple of sample_time_s (0.1 s), at most 1000 of it"},
                      Refused{"nan_weight", "track --q nan --out {D}/x",
                              "--q: expected a number >= 0, got nan" + kHelp},
                      Refused{"zero_speed_limit", "track --max-speed 0 --out {D}/x",
                              "--max-speed: expected a number > 0 or inf, got 0" + kHelp},
                      Refused{"covariance", "track --adapt-p0 1e7 --out {D}/x",
                              "--adapt-p0: expected a number in [1e-12, 1e6], got 1e7" + kHelp},
                      Refused{"forgetting", "track --adapt-forgetting 0 --out {D}/x",
                              "--adapt-forgetting: expected a number in [0.001, 1], got 0" + kHelp},
                      Refused{"negative_seed", "track --seed -1 --out {D}/x",
                              "--seed: expected an integer >= 0, got -1" + kHelp},
                      Refused{"seed_word", "compare --seed one --out {D}/x",
                              "--seed: expected an integer >= 0, got 'one'" + kHelp},
                      Refused{"samples", "identify --samples 5 --out {D}/x",
                              "--samples: expected an integer in [10, 1000000], got 5" + kHelp},
                      Refused{"sweep_weight_in_list", "sweep --q 1,-2 --r 1 --out {D}/x",
                              "--q: expected a number >= 0, got -2" + kHelp},
                      Refused{"sweep_seeds", "sweep --seeds 1,x --out {D}/x",
                              "--seeds: expected an integer >= 0, got 'x'" + kHelp},
                      Refused{"reproduce_weight", "reproduce --r 0 --out {D}/x",
                              "--r: expected a number > 0, got 0" + kHelp}),
    [](const auto& test_info) { return test_info.param.name; });

INSTANTIATE_TEST_SUITE_P(Commands, RefusedInput,
                         ::testing::Values(Refused{"unknown", "trak --out {D}/x",
                                                   "unknown command 'trak'; " + kCommands},
                                           Refused{"none", "",
                                                   "a command is required; " + kCommands}),
                         [](const auto& test_info) { return test_info.param.name; });

// Before any work: the scenario would load and the runs would start, but the folder is checked
// first. A file cannot be made a folder, nor can a folder be made inside one or inside /proc.
INSTANTIATE_TEST_SUITE_P(
    OutputFolder, RefusedInput,
    ::testing::Values(
        Refused{"track_into_a_file",
                std::string("track --scenario configs/square.yaml") + kFastController +
                    " --out {D}/file",
                "--out {D}/file: is a file, not a folder"},
        Refused{"track_under_a_file", "track --out {D}/file/run",
                "--out {D}/file/run: cannot create the folder (Not a directory)"},
        Refused{"track_into_proc", "track --out /proc/anpc-test/run",
                "--out /proc/anpc-test/run: cannot create the folder (No such file or "
                "directory)"},
        Refused{"simulate", "simulate --prbs --out {D}/file",
                "--out {D}/file: is a file, not a folder"},
        Refused{"identify", "identify --out {D}/file", "--out {D}/file: is a file, not a folder"},
        Refused{"compare", "compare --out {D}/file", "--out {D}/file: is a file, not a folder"},
        Refused{"sweep", "sweep --out {D}/file/sweep",
                "--out {D}/file/sweep: cannot create the folder (Not a directory)"},
        Refused{"reproduce", "reproduce --out {D}/file", "--out {D}/file: is a file, not a folder"},
        Refused{"plot", "plot {D}/run", "plot: {D}/run/figures: is a file, not a folder"}),
    [](const auto& test_info) { return test_info.param.name; });

// `track` of the scenario file `yaml` in `dir`, without figures, into `out`.
anpc_test::CliResult track_file(const TempDir& dir, const std::string& yaml,
                                const std::filesystem::path& out) {
  return run_cli("track --scenario " + quoted(dir / yaml) + kFastController + " --no-plots --out " +
                     quoted(out),
                 dir);
}

int samples_of(const std::filesystem::path& out) {
  return anpc_test::read_json(out / "metrics.json")["samples"].get<int>();
}

// A scenario file without duration_s runs one lap of its own trajectory: the square's 80 s at
// Ts = 0.5 s are 161 samples (not the lemniscate's 50 s).
TEST(Edges, AScenarioFileRunsOneLapOfItsTrajectory) {
  TempDir dir;
  dir.write("square.yaml", "trajectory: square\n");
  const auto out = dir / "out";
  const auto r = track_file(dir, "square.yaml", out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(samples_of(out), 161);
  const anpc_test::Table t = anpc_test::read_csv(out / "trajectory.csv");
  ASSERT_EQ(t.rows.size(), 161u);
  EXPECT_EQ(t.rows.back().at("t"), 80.0);
  EXPECT_NE(r.out.find(", 161 samples"), std::string::npos) << r.out;

  // duration_s still sets the length.
  dir.write("short.yaml", "trajectory: square\nduration_s: 20\n");
  ASSERT_EQ(track_file(dir, "short.yaml", dir / "short").exit_code, 0);
  EXPECT_EQ(samples_of(dir / "short"), 41);
}

// A file trajectory runs to the file's last row: a straight line at 0.05 m/s for 12 s.
TEST(Edges, AFileTrajectoryRunsToItsEnd) {
  TempDir dir;
  std::string csv = "t,x,y\n";
  for (int k = 0; k <= 24; ++k) {
    const double t = 0.5 * k;
    csv += std::to_string(t) + "," + std::to_string(0.05 * t) + ",0\n";
  }
  dir.write("line.csv", csv);
  dir.write("line.yaml", "trajectory:\n  kind: file\n  file: line.csv\n");
  const auto out = dir / "out";
  const auto r = track_file(dir, "line.yaml", out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const anpc_test::Table t = anpc_test::read_csv(out / "trajectory.csv");
  ASSERT_EQ(t.rows.size(), 25u);
  EXPECT_EQ(t.rows.back().at("t"), 12.0);
  EXPECT_EQ(samples_of(out), 25);
}

// track writes the report `anpc plot` writes, unless --no-report; --no-plots skips both the
// figures and the report, which embeds them.
TEST(Edges, TrackWritesItsReportUnlessTold) {
  TempDir dir;
  const std::string run =
      std::string("track --trajectory lemniscate --duration 10") + kFastController + " --out ";
  auto r = run_cli(run + quoted(dir / "full"), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;  // make test installs gnuplot
  const std::string html = anpc_test::read_text(dir / "full" / "report.html");
  EXPECT_NE(html.find("id=\"fig-"), std::string::npos);
  EXPECT_NE(html.find("id=\"anim-"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir / "full" / "figures"));
  EXPECT_NE(r.out.find(",figures/,report.html}"), std::string::npos) << r.out;

  r = run_cli(run + quoted(dir / "no-report") + " --no-report", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "no-report" / "figures"));
  EXPECT_FALSE(std::filesystem::exists(dir / "no-report" / "report.html"));
  EXPECT_NE(r.out.find(",figures/}"), std::string::npos) << r.out;

  r = run_cli(run + quoted(dir / "no-plots") + " --no-plots", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "no-plots" / "figures"));
  EXPECT_FALSE(std::filesystem::exists(dir / "no-plots" / "report.html"));
  EXPECT_NE(r.out.find(",run.json,scenario.yaml}"), std::string::npos) << r.out;
}

}  // namespace

namespace {
// A model file learnt at another step than the controller predicts at: exit 2, one line naming
// both steps, nothing written; with the prediction step set to the model's, it runs.
TEST(ControlRate, AModelFileOfAnotherStepIsRefused) {
  TempDir dir;
  const auto trained = run_cli("track --duration 10 --no-plots --out " + quoted(dir / "half"), dir);
  ASSERT_EQ(trained.exit_code, 0) << trained.err;
  const std::string model = quoted(dir / "half" / "identifier.json");
  const auto refused = run_cli("track --ts 0.02 --duration 5 --transient 2 --no-plots --model " +
                                   model + " --out " + quoted(dir / "b"),
                               dir);
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_EQ(refused.err,
            "anpc: the identifier model was trained at a step of 0.5 s; the controller predicts "
            "at 0.2 s (set prediction_step_s to the model's, or train anew)\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "b"));
  const auto used =
      run_cli("track --ts 0.02 --duration 5 --no-plots --prediction-step 0.5 --model " + model +
                  " --feedforward-model " + quoted(dir / "half" / "feedforward.json") + " --out " +
                  quoted(dir / "c"),
              dir);
  EXPECT_EQ(used.exit_code, 0) << used.err;
  const nlohmann::json metrics =
      nlohmann::json::parse(anpc_test::read_text(dir / "c" / "metrics.json"));
  EXPECT_EQ(metrics["controller"]["prediction_step_s"], 0.5);
  EXPECT_EQ(metrics["controller"]["horizon"], 5);
}
}  // namespace
