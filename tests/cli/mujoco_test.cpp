// The tool on a robot in MuJoCo: the paper's lemniscate on configs/robots/paper.xml tracked to its
// end through a learned identifier; a scenario's robot file resolved relative to the scenario and
// recorded so that the run repeats; and every bad robot file refused with one line naming it,
// exit code 2 and nothing written.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "anpc_test/cli_runner.hpp"

namespace {
using anpc_test::read_json;
using anpc_test::read_text;
using anpc_test::run_cli;
using anpc_test::TempDir;

std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

std::string paper_xml() {
  return read_text(std::filesystem::path(ANPC_SOURCE_DIR) / "configs/robots/paper.xml");
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// 20 s of the paper's lemniscate on the paper's robot in MuJoCo, with the default controller
// (identifier and feedforward trained on MuJoCo data): tracked to its end, no slip, no reversal,
// within a centimetre after the transient, and the record repeats it bit for bit.
TEST(MujocoCli, TracksTheLemniscateOnThePapersRobotAndRepeats) {
  TempDir dir;
  const auto first = dir / "first";
  const auto a = run_cli(
      "track --scenario configs/mujoco/lemniscate.yaml --duration 20 "
      "--no-plots --out " +
          quoted(first),
      dir);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const nlohmann::json m = read_json(first / "metrics.json");
  EXPECT_TRUE(m["tracking_lost"].is_null());
  EXPECT_EQ(m["wheel_slip_samples"], 0);
  EXPECT_LT(m["peak_slip_speed_mps"].get<double>(), 0.01);
  EXPECT_EQ(m["velocity_reversals_whole_run"], 0);
  const double rms = std::hypot(m["rms_after_transient"]["x"].get<double>(),
                                m["rms_after_transient"]["y"].get<double>());
  EXPECT_LT(rms, 0.01);
  EXPECT_EQ(a.err.find("slipped"), std::string::npos) << a.err;
  // The record names the robot file by its absolute path and repeats the run.
  const std::string yaml = read_text(first / "scenario.yaml");
  EXPECT_NE(yaml.find("engine: \"mujoco\""), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("/configs/robots/paper.xml"), std::string::npos) << yaml;
  const auto second = dir / "second";
  const auto b = run_cli(
      "track --scenario " + quoted(first / "scenario.yaml") + " --no-plots --out " + quoted(second),
      dir);
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_EQ(anpc_test::trajectory_without_timing(first / "trajectory.csv"),
            anpc_test::trajectory_without_timing(second / "trajectory.csv"));
}

// The robot file as --robot: the catalogue scenario's trajectory on the MuJoCo robot.
TEST(MujocoCli, RobotFlagDrivesTheRobotFile) {
  TempDir dir;
  const auto out = dir / "out";
  const auto r = run_cli(
      "track --robot configs/robots/paper.xml --controller kanayama "
      "--duration 10 --no-plots --out " +
          quoted(out),
      dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(read_text(out / "scenario.yaml").find("engine: \"mujoco\""), std::string::npos);
}

struct BadRobot {
  std::string name;
  std::string xml;                  // the robot file's text ("" : no file at all)
  std::string plant;                // extra keys of the plant section
  std::string message;              // what the one line says
  std::string names = "robot.xml";  // the file it names
};

class BadRobots : public ::testing::TestWithParam<BadRobot> {};

TEST_P(BadRobots, OneLineExit2NothingWritten) {
  TempDir dir;
  const BadRobot& bad = GetParam();
  if (!bad.xml.empty()) dir.write("robot.xml", bad.xml);
  dir.write("scenario.yaml",
            "trajectory: lemniscate\nplant:\n  engine: mujoco\n  model: robot.xml\n" + bad.plant);
  const auto out = dir / "out";
  const auto r = run_cli("track --scenario " + quoted(dir / "scenario.yaml") +
                             " --controller kanayama --no-plots --out " + quoted(out),
                         dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(r.signaled);
  EXPECT_NE(r.err.find(bad.message), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(bad.names), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

INSTANTIATE_TEST_SUITE_P(
    MujocoCli, BadRobots,
    ::testing::Values(
        BadRobot{"missing", "", "", "cannot read the robot file"},
        BadRobot{"invalid_mjcf", "<mujoco><worldbody><body name='chassis'></worldbody>", "",
                 "MuJoCo:"},
        BadRobot{"not_xml", "this is not a robot\n", "", "MuJoCo:"},
        BadRobot{"joint_missing", paper_xml(), "  right_joint: front_wheel\n",
                 "has no joint 'front_wheel'"},
        BadRobot{"body_missing", paper_xml(), "  body: base\n", "has no body 'base'"},
        BadRobot{"wrong_joint_type",
                 replaced(paper_xml(), "name=\"left_wheel\" type=\"hinge\"",
                          "name=\"left_wheel\" type=\"slide\""),
                 "", "joint 'left_wheel' is not a hinge"},
        BadRobot{"motor_missing",
                 replaced(paper_xml(), "<motor name=\"left_motor\" joint=\"left_wheel\"",
                          "<motor name=\"left_motor\" joint=\"yaw_inertia_roll\""),
                 "", "has no motor actuator"},
        BadRobot{"catalogue_key", paper_xml(), "  mass_kg: 1\n", "key of the catalogue robot",
                 "scenario.yaml: key 'plant.mass_kg'"}),
    [](const auto& param_info) { return param_info.param.name; });

// A folder given as the robot file says so.
TEST(MujocoCli, AFolderAsTheRobotFileSaysSo) {
  TempDir dir;
  const auto r =
      run_cli("track --robot configs/robots --no-plots --out " + quoted(dir / "out"), dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("is a folder"), std::string::npos) << r.err;
}

}  // namespace
