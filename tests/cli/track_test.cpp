// `anpc track` end to end: the columns of trajectory.csv and what they mean, the keys of
// metrics.json, the trained networks it writes and that reusing them gives the same run, and bad
// input (one line on stderr, exit 2, nothing written).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "anpc/core/types.hpp"
#include "anpc/ident/model.hpp"
#include "anpc_test/cli_runner.hpp"
#include "io/feedforward_json.hpp"
#include "io/model_json.hpp"

namespace {
using anpc_test::read_csv;
using anpc_test::read_json;
using anpc_test::run_cli;
using anpc_test::Table;
using anpc_test::TempDir;
using nlohmann::json;

// One run of the default controller (neural predictor and feedforward, trained first) on a short
// lemniscate, shared by the tests below.
class Track : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const auto r =
        run_cli("track --trajectory lemniscate --duration 15 --seed 3 --no-plots --out '" +
                    out().string() + "'",
                *dir_);
    exit_code_ = r.exit_code;
    err_ = r.err;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::filesystem::path out() { return *dir_ / "run"; }
  void SetUp() override { ASSERT_EQ(exit_code_, 0) << err_; }

  static TempDir* dir_;
  static int exit_code_;
  static std::string err_;
};
TempDir* Track::dir_ = nullptr;
int Track::exit_code_ = -1;
std::string Track::err_;

TEST_F(Track, TrajectoryCsvHasTheIssuesColumnsAndTheirMeaning) {
  const Table t = read_csv(out() / "trajectory.csv");
  for (const char* c : {"t", "x_r", "y_r", "theta_r", "x", "y", "theta", "v", "omega", "tau_r",
                        "tau_l", "tau_ref_r", "tau_ref_l", "e_x", "e_y", "e_theta"}) {
    EXPECT_NE(std::find(t.header.begin(), t.header.end(), c), t.header.end()) << c;
  }
  ASSERT_EQ(t.rows.size(), 31u);  // 0, 0.5, ..., 15 s
  for (std::size_t k = 0; k < t.rows.size(); ++k) {
    const auto& row = t.rows[k];
    EXPECT_DOUBLE_EQ(row.at("t"), 0.5 * static_cast<double>(k));
    // e = q_r - q in the world frame, the heading wrapped.
    EXPECT_NEAR(row.at("e_x"), row.at("x_r") - row.at("x"), 1e-12);
    EXPECT_NEAR(row.at("e_y"), row.at("y_r") - row.at("y"), 1e-12);
    EXPECT_NEAR(row.at("e_theta"), anpc::wrap_angle(row.at("theta_r") - row.at("theta")), 1e-12);
    EXPECT_LE(std::abs(row.at("e_theta")), M_PI);
    for (const auto& [name, value] : row) EXPECT_TRUE(std::isfinite(value)) << name;
  }
  // The paper's start: q(0) = (0.75, -0.25, pi/2), at rest.
  EXPECT_DOUBLE_EQ(t.rows[0].at("x"), 0.75);
  EXPECT_DOUBLE_EQ(t.rows[0].at("y"), -0.25);
  EXPECT_DOUBLE_EQ(t.rows[0].at("v"), 0.0);
}

TEST_F(Track, MetricsJsonHasEveryFigureAndMatchesTheCsv) {
  const json m = read_json(out() / "metrics.json");
  for (const char* key : {"mse", "max_abs_error_after_transient", "rms_after_transient"}) {
    ASSERT_TRUE(m.contains(key)) << key;
    for (const char* c : {"x", "y", "theta"}) EXPECT_TRUE(m[key][c].is_number()) << key << c;
  }
  for (const char* key :
       {"max_abs_torque", "control_effort", "torque_total_variation",
        "max_position_error_between_samples", "velocity_reversals_whole_run",
        "velocity_reversals_after_transient", "peak_speed_mps", "peak_angular_speed_radps",
        "reference_peak_speed_mps", "motion_limited_samples", "max_iterations_fraction"}) {
    EXPECT_TRUE(m.contains(key)) << key;
  }
  // The paper's start (0.25 m behind, at rest) without a reversal, at most twice the
  // reference's speed, within the default speed limit (docs/control.md).
  EXPECT_EQ(m["velocity_reversals_whole_run"], 0);
  EXPECT_LE(m["peak_speed_mps"].get<double>(), 2.0 * m["reference_peak_speed_mps"].get<double>());
  EXPECT_LE(m["peak_speed_mps"].get<double>(), 0.5 + 0.02);  // the disturbance may push past
  EXPECT_GT(m["peak_speed_mps"].get<double>(), 0.3);         // it had to catch up
  EXPECT_EQ(m["controller"]["max_speed_mps"], 0.5);
  // A run that tracked to its end says so.
  ASSERT_TRUE(m.contains("tracking_lost_at_s"));
  EXPECT_TRUE(m["tracking_lost_at_s"].is_null());
  EXPECT_TRUE(m["tracking_lost_reason"].is_null());
  ASSERT_TRUE(m.contains("compute_time_us"));
  for (const char* key : {"median", "p99", "max"}) {
    EXPECT_GE(m["compute_time_us"][key].get<double>(), 0.0) << key;
  }
  ASSERT_TRUE(m.contains("status_counts"));
  EXPECT_EQ(m["seed"], 3);
  // The MSE over all samples, recomputed from the CSV.
  const Table t = read_csv(out() / "trajectory.csv");
  double sx = 0, sy = 0, st = 0;
  for (const auto& row : t.rows) {
    sx += row.at("e_x") * row.at("e_x");
    sy += row.at("e_y") * row.at("e_y");
    st += row.at("e_theta") * row.at("e_theta");
  }
  const double n = static_cast<double>(t.rows.size());
  EXPECT_NEAR(m["mse"]["x"].get<double>(), sx / n, 1e-9 * (1 + sx / n));
  EXPECT_NEAR(m["mse"]["y"].get<double>(), sy / n, 1e-9 * (1 + sy / n));
  EXPECT_NEAR(m["mse"]["theta"].get<double>(), st / n, 1e-9 * (1 + st / n));
  // The defaults: neural predictor and neural feedforward.
  EXPECT_EQ(m["controller"]["predictor"], "neural");
  EXPECT_EQ(m["controller"]["feedforward"], "neural");
}

TEST_F(Track, TheTrainedNetworksAreWrittenAndReuseGivesTheSameRun) {
  ASSERT_TRUE(std::filesystem::exists(out() / "identifier.json"));
  ASSERT_TRUE(std::filesystem::exists(out() / "feedforward.json"));
  const json record = read_json(out() / "run.json");
  EXPECT_EQ(record["identifier"], "trained");
  EXPECT_EQ(record["feedforward"], "trained");
  // The feedforward file reads back bit-exactly.
  const auto ff = anpc::io::load_feedforward((out() / "feedforward.json").string());
  EXPECT_EQ(anpc::io::feedforward_to_json(ff), read_json(out() / "feedforward.json"));

  const auto again = *dir_ / "again";
  const auto r =
      run_cli("track --trajectory lemniscate --duration 15 --seed 3 --no-plots --model '" +
                  (out() / "identifier.json").string() + "' --feedforward-model '" +
                  (out() / "feedforward.json").string() + "' --out '" + again.string() + "'",
              *dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Every column but the measured compute time is the same.
  const Table first = read_csv(out() / "trajectory.csv");
  const Table second = read_csv(again / "trajectory.csv");
  ASSERT_EQ(first.rows.size(), second.rows.size());
  for (std::size_t k = 0; k < first.rows.size(); ++k) {
    for (const auto& [name, value] : first.rows[k]) {
      if (name != "compute_us") {
        EXPECT_EQ(second.rows[k].at(name), value) << name << " row " << k;
      }
    }
  }
  EXPECT_EQ(read_json(again / "metrics.json")["mse"], read_json(out() / "metrics.json")["mse"]);
}

TEST_F(Track, ABadFeedforwardFileIsOneLineNamingTheKeyAndWritesNothing) {
  json broken = read_json(out() / "feedforward.json");
  broken["sizes"]["hidden"] = "eleven";
  dir_->write("broken.json", broken.dump());
  const auto target = *dir_ / "never";
  const auto r = run_cli("track --trajectory lemniscate --duration 5 --no-plots --model '" +
                             (out() / "identifier.json").string() + "' --feedforward-model '" +
                             (*dir_ / "broken.json").string() + "' --out '" + target.string() + "'",
                         *dir_);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(r.signaled);
  EXPECT_NE(r.err.find("broken.json"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("sizes.hidden"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(target));
}

TEST(TrackInput, AMissingModelFileIsRejected) {
  TempDir dir;
  const auto r = run_cli(
      "track --model '" + (dir / "nope.json").string() + "' --out '" + (dir / "x").string() + "'",
      dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nope.json"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "x"));
}

}  // namespace

namespace {

// The identifier's check is printed and recorded; a usable model passes it silently.
TEST_F(Track, TheIdentifiersValidationCheckIsRecorded) {
  const json m = read_json(out() / "metrics.json");
  ASSERT_TRUE(m.contains("identifier_check"));
  const json& c = m["identifier_check"];
  EXPECT_EQ(c["steps"], 5);
  EXPECT_GT(c["rms_displacement_m"].get<double>(), 0.0);
  EXPECT_LT(c["relative_error"].get<double>(), 0.1);
  EXPECT_TRUE(c["usable"].get<bool>());
  EXPECT_EQ(err_.find("warning"), std::string::npos) << err_;
  EXPECT_EQ(m["controller"]["estimator"], "none");  // the ideal sensor: no filter
}

// A model too poor to control with (an untrained network) is a warning naming the figure.
TEST(TrackInput, AnUntrainedIdentifierIsAWarningThatNamesTheFigure) {
  TempDir dir;
  const auto model = anpc::ident::IdentifierModel::untrained(
      anpc::ident::ModelForm::Increment, anpc::ident::IncrementCoordinates::Arc, 6, true, 0.5, 9);
  anpc::io::save_model(dir / "untrained.json", model);
  const auto r =
      run_cli("track --duration 5 --no-plots --feedforward model-inverse --model '" +
                  (dir / "untrained.json").string() + "' --out '" + (dir / "out").string() + "'",
              dir);
  EXPECT_NE(r.err.find("warning: the identifier predicts 5 samples ahead with a position error"),
            std::string::npos)
      << r.err;
  const json m = read_json(dir / "out" / "metrics.json");
  EXPECT_FALSE(m["identifier_check"]["usable"].get<bool>());
  EXPECT_GT(m["identifier_check"]["relative_error"].get<double>(), 0.1);
}

// A real sensor from a scenario file: the EKF is chosen, the keys are read, and the run stays
// on the path; a bad key of the new sections is one line naming it.
TEST(TrackInput, ARealSensorScenarioRunsBehindTheEkf) {
  TempDir dir;
  {
    std::ofstream f(dir / "noisy.yaml");
    f << "name: noisy\nduration_s: 20\nsensor:\n  noise_std_position_m: 0.01\n"
         "  noise_std_heading_rad: 0.02\n  delay_samples: 1\n  dropout_probability: 0.05\n"
         "  encoders:\n    noise_std_radps: 0.05\n    counts_per_revolution: 512\n"
         "estimator:\n  process_linear_acceleration_std_mps2: 0.002\n";
  }
  const auto r =
      run_cli("track --scenario '" + (dir / "noisy.yaml").string() +
                  "' --predictor nominal --feedforward model-inverse --no-plots --out '" +
                  (dir / "out").string() + "'",
              dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json m = read_json(dir / "out" / "metrics.json");
  EXPECT_EQ(m["controller"]["estimator"], "ekf");
  EXPECT_LT(m["max_position_error_at_samples_after_transient"].get<double>(), 0.05);
  const json record = read_json(dir / "out" / "run.json");
  EXPECT_EQ(record["scenario"]["sensor"]["encoders"]["counts_per_revolution"], 512);
  EXPECT_EQ(record["scenario"]["estimator"]["process_linear_acceleration_std_mps2"], 0.002);
  // --estimator none overrides the scenario.
  const auto off = run_cli("track --scenario '" + (dir / "noisy.yaml").string() +
                               "' --estimator none --predictor nominal --feedforward "
                               "model-inverse --no-plots --out '" +
                               (dir / "off").string() + "'",
                           dir);
  // Without the filter, 1 cm of noise and a sample of delay lose the robot: exit code 3, the
  // reason on stderr, the outputs up to there.
  EXPECT_EQ(off.exit_code, 3) << off.err;
  EXPECT_NE(off.err.find("tracking lost: the position error"), std::string::npos) << off.err;
  const json off_metrics = read_json(dir / "off" / "metrics.json");
  EXPECT_EQ(off_metrics["controller"]["estimator"], "none");
  ASSERT_TRUE(off_metrics["tracking_lost_at_s"].is_number());
  EXPECT_EQ(off_metrics["tracking_lost_reason"], "position_error");
  const Table off_rows = read_csv(dir / "off" / "trajectory.csv");
  ASSERT_FALSE(off_rows.rows.empty());
  EXPECT_EQ(off_rows.rows.back().at("t"), off_metrics["tracking_lost_at_s"].get<double>());
  EXPECT_EQ(static_cast<int>(off_rows.rows.size()), off_metrics["samples"].get<int>());

  {
    std::ofstream f(dir / "bad.yaml");
    f << "sensor:\n  encoders:\n    counts: 512\n";
  }
  const auto bad = run_cli("track --scenario '" + (dir / "bad.yaml").string() + "' --out '" +
                               (dir / "bad").string() + "'",
                           dir);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("counts"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad"));
  {
    std::ofstream f(dir / "kind.yaml");
    f << "estimator:\n  kind: ukf\n";
  }
  const auto kind = run_cli("track --scenario '" + (dir / "kind.yaml").string() + "' --out '" +
                                (dir / "kind").string() + "'",
                            dir);
  EXPECT_EQ(kind.exit_code, 2);
  EXPECT_NE(kind.err.find("expected one of: auto, none, ekf"), std::string::npos) << kind.err;
}

}  // namespace

namespace {
// The speed limits hold within 1 % on the catalogue robot for anpc; on one with a motor lag they
// are soft, and the run says so (docs/control.md, "Speed limits").
TEST(TrackInput, APeakSpeedAboveTheLimitIsAWarningAndInTheMetrics) {
  TempDir dir;
  dir.write("lag.yaml", "plant: {actuator_time_constant_s: 0.05}\n");
  const auto lagged =
      run_cli("track --scenario '" + (dir / "lag.yaml").string() +
                  "' --controller linear-mpc --no-plots --out '" + (dir / "lag").string() + "'",
              dir);
  ASSERT_EQ(lagged.exit_code, 0) << lagged.err;
  EXPECT_NE(lagged.err.find("% above the speed limit of 0.5 m/s"), std::string::npos) << lagged.err;
  const json m = read_json(dir / "lag" / "metrics.json");
  EXPECT_TRUE(m["speed_limit_exceeded"].get<bool>());
  EXPECT_GT(m["peak_speed_mps"].get<double>(), 0.505);
  EXPECT_EQ(m["max_speed_mps"].get<double>(), 0.5);

  const auto catalogue =
      run_cli("track --predictor nominal --feedforward model-inverse --no-plots --out '" +
                  (dir / "catalogue").string() + "'",
              dir);
  ASSERT_EQ(catalogue.exit_code, 0) << catalogue.err;
  EXPECT_EQ(catalogue.err.find("above the speed limit"), std::string::npos) << catalogue.err;
  EXPECT_FALSE(read_json(dir / "catalogue" / "metrics.json")["speed_limit_exceeded"].get<bool>());
}
}  // namespace
