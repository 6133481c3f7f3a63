// `anpc identify` end to end: the files it writes, the metrics it reports (the default form meets
// the targets of docs/identification.md, "Measured figures"), and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "anpc_test/cli_runner.hpp"
#include "io/model_json.hpp"

namespace {
using anpc_test::read_json;
using anpc_test::run_cli;
using anpc_test::TempDir;
using nlohmann::json;

TEST(Identify, DefaultFormMeetsTheTargetsAndWritesEveryFile) {
  TempDir dir;
  const auto out = dir / "id";
  const auto r = run_cli("identify --seed 1 --out '" + out.string() + "'", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"model.json", "identification.csv", "metrics.json", "run.json"}) {
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  }
  const json m = read_json(out / "metrics.json");
  for (const char* key :
       {"train_mse_series_parallel", "train_mse_parallel", "validation_mse_series_parallel",
        "validation_mse_parallel", "validation_mse_5_steps_ahead", "jacobian_error"}) {
    ASSERT_TRUE(m.contains(key)) << key;
    for (const char* c : {"x", "y", "theta"}) ASSERT_TRUE(m[key][c].is_number()) << key << c;
  }
  for (const char* key : {"epochs", "training_seconds", "seed"}) EXPECT_TRUE(m.contains(key));
  for (const char* c : {"x", "y", "theta"}) {
    EXPECT_LE(m["train_mse_parallel"][c].get<double>(), 5.7e-6) << c;
    EXPECT_LE(m["validation_mse_parallel"][c].get<double>(), 1e-4) << c;
    EXPECT_LE(m["jacobian_error"][c].get<double>(), 0.05) << c;
  }
  EXPECT_EQ(m["seed"], 1);
  EXPECT_EQ(read_json(out / "run.json")["command"], "identify");

  // The model file loads, and records how it was trained.
  const auto model = anpc::io::load_model((out / "model.json").string());
  EXPECT_EQ(model.form, anpc::ident::ModelForm::Increment);
  EXPECT_EQ(model.training.training_samples, 1000);

  // identification.csv: a header, then one row per sample of each set.
  std::istringstream csv(anpc_test::read_text(out / "identification.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("set,t,tau_r_excitation,tau_l_excitation,tau_r,tau_l,x,y,theta,", 0), 0u)
      << line;
  int training = 0, validation = 0;
  while (std::getline(csv, line)) {
    if (line.rfind("training,", 0) == 0) ++training;
    if (line.rfind("validation,", 0) == 0) ++validation;
  }
  EXPECT_EQ(training, 1000);
  EXPECT_EQ(validation, 1000);
}

TEST(Identify, PaperFormRunsAndReportsItsFigures) {
  TempDir dir;
  const auto out = dir / "paper";
  const auto r = run_cli(
      "identify --form paper --samples 125 --validation-samples 125 --out '" + out.string() + "'",
      dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json m = read_json(out / "metrics.json");
  EXPECT_EQ(m["form"], "paper");
  EXPECT_TRUE(m["jacobian_error"]["theta"].is_number());
}

// A motor lag (the suite's actuator-lag, 0.05 s) takes a second torque in the identifier's input,
// chosen from the data and said so; one torque back, when asked for, errs several times more five
// samples ahead (docs/identification.md: 3.9 against 0.5 mm with 1000 samples).
TEST(Identify, AMotorLagTakesTwoTorquesBack) {
  TempDir dir;
  const std::string scenario = (dir / "lag.yaml").string();
  {
    std::ofstream(scenario) << "sample_time_s: 0.5\n"
                               "plant: {mass_kg: 0.65, inertia_kgm2: 0.36, axle_length_m: 0.105,\n"
                               "        wheel_radius_m: 0.033, actuator_time_constant_s: 0.05}\n";
  }
  double error[2] = {};
  for (const int given : {0, 1}) {
    const auto out = dir / ("h" + std::to_string(given));
    const auto r =
        run_cli("identify --scenario '" + scenario + "' --torque-history " + std::to_string(given) +
                    " --samples 500 --out '" + out.string() + "'",
                dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json m = read_json(out / "metrics.json");
    const int expected = given == 0 ? 2 : 1;
    EXPECT_EQ(m["torque_history"]["previous_torques"], expected);
    EXPECT_EQ(m["torque_history"]["chosen_from_data"], given == 0);
    EXPECT_EQ(anpc::io::load_model((out / "model.json").string()).torque_history, expected);
    EXPECT_EQ(read_json(out / "run.json")["identification"]["torque_history"], given);
    EXPECT_NE(r.out.find(given == 0 ? "2 torques back (from the data)" : "1 torque back"),
              std::string::npos)
        << r.out;
    error[given] = m["check"]["rms_position_error_m"].get<double>();
  }
  EXPECT_LT(error[0], 0.5 * error[1]) << error[0] << " m against " << error[1] << " m";
}

TEST(Identify, BadInputExitsWithCode2AndWritesNothing) {
  TempDir dir;
  const auto out = dir / "never";
  for (const std::string args :
       {"--form absolute", "--samples 3", "--samples many", "--optimizer newton",
        "--scenario no_such_file.yaml", "--disturbance strong", "--seed -1", "--torque-history 5",
        "--torque-history -1"}) {
    const auto r = run_cli("identify " + args + " --out '" + out.string() + "'", dir);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_FALSE(r.signaled);
    EXPECT_FALSE(r.err.empty()) << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  }
}

}  // namespace

namespace {
std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

double position_rms_after(const std::filesystem::path& metrics) {
  const json m = read_json(metrics);
  return std::hypot(m["rms_after_transient"]["x"].get<double>(),
                    m["rms_after_transient"]["y"].get<double>());
}

// A log of the robot under another controller (track's own trajectory.csv of a Kanayama run)
// trains an identifier that tracks the lemniscate within 1.5x the recipe's own identification.
TEST(IdentifyLog, ATrackRunsTrajectoryTrainsAModelThatTracks) {
  TempDir dir;
  const auto kanayama = run_cli(
      "track --controller kanayama --duration 300 --no-plots --out " + quoted(dir / "kan"), dir);
  ASSERT_EQ(kanayama.exit_code, 0) << kanayama.err;
  const auto learnt = run_cli(
      "identify --log " + quoted(dir / "kan" / "trajectory.csv") + " --out " + quoted(dir / "id"),
      dir);
  ASSERT_EQ(learnt.exit_code, 0) << learnt.err;
  const json m = read_json(dir / "id" / "metrics.json");
  EXPECT_TRUE(m["jacobian_error"]["x"].is_null());  // no plant to differentiate
  const json record = read_json(dir / "id" / "run.json");
  EXPECT_EQ(record["identification"]["samples"], 450);
  EXPECT_EQ(record["identification"]["validation_samples"], 150);

  const auto with_log = run_cli("track --model " + quoted(dir / "id" / "model.json") +
                                    " --no-plots --out " + quoted(dir / "log"),
                                dir);
  ASSERT_EQ(with_log.exit_code, 0) << with_log.err;
  const auto recipe = run_cli("track --no-plots --out " + quoted(dir / "recipe"), dir);
  ASSERT_EQ(recipe.exit_code, 0) << recipe.err;
  EXPECT_LE(position_rms_after(dir / "log" / "metrics.json"),
            1.5 * position_rms_after(dir / "recipe" / "metrics.json"));
}

// A bad log: one line naming the file and what is wrong, exit 2, nothing written.
TEST(IdentifyLog, ABadLogIsOneLineAndExit2) {
  TempDir dir;
  std::string rows;  // 200 rows, too few to train on
  for (int k = 0; k < 200; ++k) {
    rows += std::to_string(0.5 * k) + ",0.01,0.01," + std::to_string(0.01 * k) + ",0,0\n";
  }
  const std::string header = "t,tau_r,tau_l,x,y,theta\n";
  const struct {
    std::string name, text, expected;
  } cases[] = {
      {"missing", "t,tau_r,x,y,theta\n0,0,0,0,0\n", "missing column 'tau_l' in the header"},
      {"nan", header + "0,0,0,0,0,0\n0.5,nan,0,0,0,0\n",
       "line 3, column 'tau_r': expected a finite number, got 'nan'"},
      {"time", header + "0,0,0,0,0,0\n0,0,0,0,0,0\n",
       "line 3: expected strictly increasing t, got 0 after 0"},
      {"spacing", header + "0,0,0,0,0,0\n0.5,0,0,0,0,0\n1.1,0,0,0,0,0\n",
       "line 3: expected rows 0.55 s apart (their mean) within 1 %, got 0.5 s"},
      {"few", header + rows,
       "expected at least 251 rows to train on (200 training samples, then a quarter of the log "
       "for validation), got 200"},
      {"one_wheel", "t,tau_r,tau_l,x,y,theta,wheel_speed_r\n0,0,0,0,0,0,1\n0.5,0,0,0,0,0,1\n",
       "expected both wheel_speed_r and wheel_speed_l, or neither, got one"},
  };
  for (const auto& c : cases) {
    const auto file = dir / (c.name + ".csv");
    dir.write(c.name + ".csv", c.text);
    const auto r = run_cli("identify --log " + quoted(file) + " --out " + quoted(dir / "out"), dir);
    EXPECT_EQ(r.exit_code, 2) << c.name << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("anpc: " + file.string() + ": " + c.expected, 0), 0U) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out")) << c.name;
  }
}
}  // namespace
