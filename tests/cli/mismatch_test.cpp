// `anpc track` on a plant that differs from the catalogue (configs/mismatch.yaml: wheel friction,
// a motor lag, unequal wheel radii): the run works end to end, its scenario.yaml records the
// plant's new keys and no nominal model, and the nominal predictor, which believes the catalogue
// robot, tracks clearly worse there than on the catalogue plant. A nominal model given in the
// scenario is recorded and used.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "anpc_test/cli_runner.hpp"

namespace {
using anpc_test::read_json;
using anpc_test::read_text;
using anpc_test::run_cli;
using anpc_test::TempDir;

// The model-based controller alone (no training): its predictor and feedforward are the
// catalogue robot's.
const std::string kNominal = " -N 5 --predictor nominal --feedforward model-inverse --no-plots";

double position_rms_after_transient(const std::filesystem::path& metrics) {
  const nlohmann::json m = read_json(metrics)["rms_after_transient"];
  return std::hypot(m["x"].get<double>(), m["y"].get<double>());
}

TEST(Mismatch, TheNominalPredictorTracksWorseOnAPlantItDoesNotKnow) {
  TempDir dir;
  const auto catalogue = dir / "catalogue";
  const auto mismatch = dir / "mismatch";
  const auto a = run_cli(
      "track --scenario configs/lemniscate.yaml" + kNominal + " --out '" + catalogue.string() + "'",
      dir);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto b = run_cli(
      "track --scenario configs/mismatch.yaml" + kNominal + " --out '" + mismatch.string() + "'",
      dir);
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const nlohmann::json metrics = read_json(mismatch / "metrics.json");
  EXPECT_TRUE(metrics["tracking_lost"].is_null());
  const double on_catalogue = position_rms_after_transient(catalogue / "metrics.json");
  const double on_mismatch = position_rms_after_transient(mismatch / "metrics.json");
  RecordProperty("position_rms_catalogue_m", std::to_string(on_catalogue));
  RecordProperty("position_rms_mismatch_m", std::to_string(on_mismatch));
  EXPECT_GT(on_mismatch, 2.0 * on_catalogue);

  const std::string yaml = read_text(mismatch / "scenario.yaml");
  for (const char* key : {"viscous_friction_Nms", "coulomb_friction_Nm", "actuator_time_constant_s",
                          "wheel_radius_right_m", "rk4_steps_per_panel"}) {
    EXPECT_NE(yaml.find(key), std::string::npos) << key;
  }
  EXPECT_EQ(yaml.find("nominal_model"), std::string::npos) << "the catalogue is not written";
  EXPECT_EQ(read_text(catalogue / "scenario.yaml").find("friction"), std::string::npos);
}

TEST(Mismatch, AScenariosNominalModelIsUsedAndRecorded) {
  TempDir dir;
  const auto scenario = dir / "told.yaml";
  // The plant's own mass, told to the controllers: they then believe a heavier robot.
  std::ofstream(scenario) << "duration_s: 20\nplant: {mass_kg: 1.3}\n"
                             "controller:\n  nominal_model: {mass_kg: 1.3}\n";
  const auto told = dir / "told";
  const auto untold = dir / "untold";
  const auto a = run_cli(
      "track --scenario '" + scenario.string() + "'" + kNominal + " --out '" + told.string() + "'",
      dir);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const nlohmann::json model = read_json(told / "run.json")["controller"]["nominal_model"];
  EXPECT_EQ(model["mass_kg"], 1.3);
  EXPECT_EQ(model["wheel_radius_m"], 0.033);  // the catalogue's, not named
  std::ofstream(scenario) << "duration_s: 20\nplant: {mass_kg: 1.3}\n";
  const auto b = run_cli("track --scenario '" + scenario.string() + "'" + kNominal + " --out '" +
                             untold.string() + "'",
                         dir);
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_FALSE(read_json(untold / "run.json")["controller"].contains("nominal_model"));
  // Knowing the plant's mass changes what the controller does.
  EXPECT_NE(read_json(told / "metrics.json")["mse"], read_json(untold / "metrics.json")["mse"]);
}

}  // namespace
