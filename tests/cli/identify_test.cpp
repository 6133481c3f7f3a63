// `anpc identify` end to end: the files it writes, the metrics it reports (the default form meets
// the targets of docs/identification.md, "Measured figures"), and bad input.
#include <gtest/gtest.h>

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

TEST(Identify, BadInputExitsWithCode2AndWritesNothing) {
  TempDir dir;
  const auto out = dir / "never";
  for (const std::string args :
       {"--form absolute", "--samples 3", "--samples many", "--optimizer newton",
        "--scenario no_such_file.yaml", "--disturbance strong", "--seed -1"}) {
    const auto r = run_cli("identify " + args + " --out '" + out.string() + "'", dir);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_FALSE(r.signaled);
    EXPECT_FALSE(r.err.empty()) << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  }
}

}  // namespace
