// `anpc simulate` end to end: the files it writes, an independent replay of its torques, and
// every kind of bad input.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "anpc_test/cli_runner.hpp"

namespace {
using anpc_test::run_cli;
using anpc_test::TempDir;

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  [[nodiscard]] std::size_t col(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

Table read_csv(const std::filesystem::path& p) {
  std::istringstream in(anpc_test::read_text(p));
  Table t;
  std::string line;
  std::getline(in, line);
  std::stringstream h(line);
  for (std::string cell; std::getline(h, cell, ',');) t.header.push_back(cell);
  while (std::getline(in, line)) {
    std::stringstream r(line);
    std::vector<double> row;
    for (std::string cell; std::getline(r, cell, ',');) row.push_back(std::stod(cell));
    t.rows.push_back(row);
  }
  return t;
}

// The paper's plant written again from eqs. 4, 8 and 9, independently of the library:
// plain RK4 with many substeps, torques held over the sample, disturbance 0.01 sin(2t).
using State = Eigen::Matrix<double, 5, 1>;
State paper_plant_rhs(const State& s, double t, double tau_r, double tau_l) {
  const double M = 0.65, I = 0.36, L = 0.105, r = 0.033;
  const double d = 0.01 * std::sin(2.0 * t);
  State ds;
  ds << s[3] * std::cos(s[2]), s[3] * std::sin(s[2]), s[4], (tau_l + tau_r) / (M * r) + d,
      L * (tau_l - tau_r) / (2.0 * r * I) + d;
  return ds;
}

State replay_sample(State s, double t0, double ts, double tau_r, double tau_l) {
  const int n = 2000;
  const double h = ts / n;
  for (int i = 0; i < n; ++i) {
    const double t = t0 + i * h;
    const State k1 = paper_plant_rhs(s, t, tau_r, tau_l);
    const State k2 = paper_plant_rhs(s + 0.5 * h * k1, t + 0.5 * h, tau_r, tau_l);
    const State k3 = paper_plant_rhs(s + 0.5 * h * k2, t + 0.5 * h, tau_r, tau_l);
    const State k4 = paper_plant_rhs(s + h * k3, t + h, tau_r, tau_l);
    s += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return s;
}

TEST(Simulate, PrbsRunAgreesWithAnIndependentReplayOfItsTorques) {
  TempDir dir;
  const auto r = run_cli("simulate --scenario configs/lemniscate.yaml --prbs --seed 7 --out '" +
                             (dir / "run").string() + "'",
                         dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Table t = read_csv(dir / "run" / "simulation.csv");
  ASSERT_EQ(t.header,
            (std::vector<std::string>{"t", "x", "y", "theta", "v", "omega", "tau_r", "tau_l"}));
  ASSERT_EQ(t.rows.size(), 101u);
  State s;
  s << 0.75, -0.25, M_PI / 2, 0, 0;
  double worst_pos = 0, worst_theta = 0;
  for (std::size_t k = 0; k < t.rows.size(); ++k) {
    const auto& row = t.rows[k];
    worst_pos = std::max({worst_pos, std::abs(row[1] - s[0]), std::abs(row[2] - s[1])});
    worst_theta = std::max(worst_theta, std::abs(row[3] - s[2]));
    s = replay_sample(s, row[0], 0.5, row[6], row[7]);
  }
  EXPECT_LT(worst_pos, 1e-6);
  EXPECT_LT(worst_theta, 1e-6);

  const auto run = nlohmann::json::parse(anpc_test::read_text(dir / "run" / "run.json"));
  EXPECT_EQ(run["seed"], 7);
  EXPECT_EQ(run["command"], "simulate");
  EXPECT_EQ(run["version"], ANPC_VERSION);
  EXPECT_EQ(run["scenario"]["trajectory"]["kind"], "lemniscate");
  EXPECT_DOUBLE_EQ(run["scenario"]["disturbance"]["linear"][0]["amplitude"], 0.01);
}

TEST(Simulate, SameSeedSameFileOtherSeedOtherFile) {
  TempDir dir;
  for (const char* name : {"a", "b"}) {
    ASSERT_EQ(run_cli(std::string("simulate --prbs --seed 3 --duration 10 --out '") +
                          (dir / name).string() + "'",
                      dir)
                  .exit_code,
              0);
  }
  ASSERT_EQ(
      run_cli("simulate --prbs --seed 4 --duration 10 --out '" + (dir / "c").string() + "'", dir)
          .exit_code,
      0);
  const auto a = anpc_test::read_text(dir / "a" / "simulation.csv");
  EXPECT_EQ(a, anpc_test::read_text(dir / "b" / "simulation.csv"));
  EXPECT_NE(a, anpc_test::read_text(dir / "c" / "simulation.csv"));
}

TEST(Simulate, TorqueFileIsHeldAndReplayed) {
  TempDir dir;
  dir.write("tau.csv", "t,tau_r,tau_l\n0,0.001,0.001\n2,0.001,0.003\n4,0,0\n");
  const auto r = run_cli("simulate --disturbance none --torques '" + (dir / "tau.csv").string() +
                             "' --out '" + (dir / "run").string() + "'",
                         dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Table t = read_csv(dir / "run" / "simulation.csv");
  ASSERT_EQ(t.rows.size(), 9u);  // 0 .. 4 s, the file's last time
  EXPECT_DOUBLE_EQ(t.rows[0][t.col("tau_l")], 0.001);
  EXPECT_DOUBLE_EQ(t.rows[3][t.col("tau_l")], 0.001);
  EXPECT_DOUBLE_EQ(t.rows[4][t.col("tau_l")], 0.003);
  EXPECT_DOUBLE_EQ(t.rows[8][t.col("tau_l")], 0.0);
  // Equal torques from rest for 2 s: v = 2 tau t / (M r).
  EXPECT_NEAR(t.rows[4][t.col("v")], 2 * 0.001 * 2.0 / (0.65 * 0.033), 1e-12);
  EXPECT_NEAR(t.rows[4][t.col("omega")], 0.0, 1e-15);
}

TEST(Simulate, HelpAndVersion) {
  TempDir dir;
  auto r = run_cli("--version", dir);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find(ANPC_VERSION), std::string::npos);
  r = run_cli("--help", dir);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("simulate"), std::string::npos);
  r = run_cli("simulate --help", dir);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--torques"), std::string::npos);
}

struct BadInput {
  std::string name;
  std::string file_name;  // written into the scratch folder when not empty
  std::string file_content;
  std::string args;           // {F} stands for the written file
  std::string expect_in_err;  // a piece of the one-line message
};

void PrintTo(const BadInput& c, std::ostream* os) { *os << c.name << ": anpc " << c.args; }

class SimulateBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(SimulateBadInput, OneLineOnStderrExitTwoNoOutput) {
  const BadInput& c = GetParam();
  TempDir dir;
  std::string args = c.args;
  if (!c.file_name.empty()) {
    dir.write(c.file_name, c.file_content);
    const auto pos = args.find("{F}");
    if (pos != std::string::npos) args.replace(pos, 3, "'" + (dir / c.file_name).string() + "'");
  }
  const auto out = dir / "out";
  const auto r = run_cli(args + " --out '" + out.string() + "'", dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(r.signaled);
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(c.expect_in_err), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out / "simulation.csv"));
  EXPECT_FALSE(std::filesystem::exists(out / "run.json"));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, SimulateBadInput,
    ::testing::Values(
        BadInput{"missing_scenario", "", "", "simulate --prbs --scenario /nonexistent/x.yaml",
                 "cannot read the file"},
        BadInput{"malformed_yaml", "s.yaml", "plant: [1, 2\n", "simulate --prbs --scenario {F}",
                 "not valid YAML"},
        BadInput{"unknown_key", "s.yaml", "plant:\n  mass: 1\n", "simulate --prbs --scenario {F}",
                 "plant.mass"},
        BadInput{"wrong_type", "s.yaml", "plant:\n  mass_kg: heavy\n",
                 "simulate --prbs --scenario {F}", "plant.mass_kg"},
        BadInput{"out_of_range", "s.yaml", "sample_time_s: -1\n", "simulate --prbs --scenario {F}",
                 "sample_time_s"},
        BadInput{"nan_value", "s.yaml", "plant:\n  inertia_kgm2: .nan\n",
                 "simulate --prbs --scenario {F}", "inertia_kgm2"},
        BadInput{"negative_friction", "s.yaml", "plant:\n  viscous_friction_Nms: [0.001, -1]\n",
                 "simulate --prbs --scenario {F}", "plant.viscous_friction_Nms"},
        BadInput{"one_wheel_friction", "s.yaml", "plant:\n  coulomb_friction_Nm: 0.001\n",
                 "simulate --prbs --scenario {F}", "plant.coulomb_friction_Nm"},
        BadInput{"negative_lag", "s.yaml", "plant:\n  actuator_time_constant_s: -0.1\n",
                 "simulate --prbs --scenario {F}", "plant.actuator_time_constant_s"},
        BadInput{"zero_wheel_radius", "s.yaml", "plant:\n  wheel_radius_left_m: 0\n",
                 "simulate --prbs --scenario {F}", "plant.wheel_radius_left_m"},
        BadInput{"zero_nominal_mass", "s.yaml", "controller:\n  nominal_model: {mass_kg: 0}\n",
                 "track --scenario {F}", "controller.nominal_model.mass_kg"},
        BadInput{"unknown_nominal_key", "s.yaml", "controller:\n  nominal_model: {mass: 1}\n",
                 "track --scenario {F}", "controller.nominal_model.mass"},
        BadInput{"unknown_trajectory", "s.yaml", "trajectory: spiral\n",
                 "simulate --prbs --scenario {F}", "trajectory"},
        BadInput{"unknown_disturbance_kind", "s.yaml",
                 "disturbance:\n  linear:\n    - {kind: saw, amplitude: 1}\n",
                 "simulate --prbs --scenario {F}", "disturbance.linear[0].kind"},
        BadInput{"negative_duration", "", "", "simulate --prbs --duration -3", "--duration"},
        BadInput{"neither_prbs_nor_torques", "", "", "simulate", "--prbs or --torques"},
        BadInput{"missing_torque_file", "", "", "simulate --torques /nonexistent.csv",
                 "cannot read the file"},
        BadInput{"nan_in_torques", "tau.csv", "t,tau_r,tau_l\n0,0,0\n1,nan,0\n",
                 "simulate --torques {F}", "line 3, column 'tau_r'"},
        BadInput{"non_monotonic_time", "tau.csv", "t,tau_r,tau_l\n0,0,0\n1,0,0\n0.5,0,0\n",
                 "simulate --torques {F}", "strictly increasing t"},
        BadInput{"missing_column", "tau.csv", "t,tau_r\n0,0\n", "simulate --torques {F}",
                 "missing column 'tau_l'"},
        BadInput{"text_in_torques", "tau.csv", "t,tau_r,tau_l\n0,zero,0\n",
                 "simulate --torques {F}", "expected a finite number"}),
    [](const auto& test_info) { return test_info.param.name; });

TEST(Simulate, AFailedRunLeavesAnEarlierOutputIntact) {
  TempDir dir;
  const auto out = (dir / "out").string();
  ASSERT_EQ(run_cli("simulate --prbs --duration 5 --out '" + out + "'", dir).exit_code, 0);
  const auto before = anpc_test::read_text(dir / "out" / "simulation.csv");
  dir.write("tau.csv", "t,tau_r,tau_l\n0,0,0\n1,inf,0\n");
  EXPECT_EQ(
      run_cli("simulate --torques '" + (dir / "tau.csv").string() + "' --out '" + out + "'", dir)
          .exit_code,
      2);
  EXPECT_EQ(anpc_test::read_text(dir / "out" / "simulation.csv"), before);
}

}  // namespace
