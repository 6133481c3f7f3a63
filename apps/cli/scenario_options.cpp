#include "cli/scenario_options.hpp"

#include <filesystem>

#include "cli/flag_checks.hpp"
#include "io/error.hpp"
#include "io/scenario_yaml.hpp"
#include "tool/common.hpp"

namespace anpc::cli {

void ScenarioOptions::add_to(CLI::App& app, const std::string& default_out, bool with_trajectory) {
  out = default_out;
  app.add_option("--scenario", scenario,
                 "scenario YAML file (docs/scenarios.md) or a built-in: lemniscate, square");
  app.add_option("--seed", seed, "seed of every random draw (overrides the scenario)")
      ->check(non_negative_integer());
  app.add_option("--duration", duration_s, "run length [s] (overrides the scenario)")
      ->check(number_in(io::kDurationRange.min, io::kDurationRange.max));
  app.add_option("--ts", sample_time_s, "sampling time [s] (overrides the scenario)")
      ->check(number_in(io::kSampleTimeRange.min, io::kSampleTimeRange.max));
  app.add_option("--disturbance", disturbance, "none or paper (overrides the scenario)")
      ->check(CLI::IsMember({"none", "paper"}));
  if (with_trajectory) {
    app.add_option("--trajectory", trajectory,
                   "lemniscate, square, circle, line or a CSV file with t,x,y[,theta]");
  }
  app.add_option("--estimator", estimator,
                 "state estimator of every controller: auto (the EKF when the sensor is not "
                 "ideal), none or ekf (overrides the scenario)")
      ->check(CLI::IsMember({"auto", "none", "ekf"}));
  add_robot_option(app, robot);
  app.add_option("--out", out, "output folder")->capture_default_str();
}

sim::Scenario ScenarioOptions::resolve(const sim::Scenario& fallback) const {
  sim::Scenario s = scenario.empty() ? fallback : io::scenario_by_name_or_file(scenario);
  if (trajectory) {
    const auto kind = sim::trajectory_kind_from_string(*trajectory);
    if (kind && *kind != sim::TrajectorySpec::Kind::File) {
      if (*kind != s.trajectory.kind) {
        // A built-in case brings its own defaults (initial pose, length, disturbance kept).
        const sim::Scenario base = *kind == sim::TrajectorySpec::Kind::Square ? sim::paper_square()
                                   : *kind == sim::TrajectorySpec::Kind::Lemniscate
                                       ? sim::paper_lemniscate()
                                       : sim::Scenario{};
        s.trajectory = base.trajectory;
        s.trajectory.kind = *kind;
        s.initial_pose = base.initial_pose;
        s.duration_s = base.duration_s;
        s.name = std::string(sim::to_string(*kind));
      }
    } else if (std::filesystem::path(*trajectory).extension() == ".csv" ||
               std::filesystem::exists(*trajectory)) {
      s.trajectory.kind = sim::TrajectorySpec::Kind::File;
      s.trajectory.file = *trajectory;
      s.initial_pose.reset();
      s.duration_s.reset();
      s.name = std::filesystem::path(*trajectory).stem().string();
    } else {
      throw io::input_error(
          "--trajectory", "",
          "expected lemniscate, square, circle, line or a CSV file, got '" + *trajectory + "'");
    }
  }
  if (robot) tool::use_robot_file(s, *robot);
  if (seed) s.seed = *seed;
  if (estimator) {
    s.estimator_kind =
        *estimator == "auto" ? std::nullopt : estimation::estimator_kind_from_string(*estimator);
  }
  if (duration_s) s.duration_s = *duration_s;
  if (sample_time_s) s.sample_time_s = *sample_time_s;
  if (disturbance) {
    s.robot.disturbance =
        *disturbance == "paper" ? plant::Disturbance::paper() : plant::Disturbance::none();
  }
  return s;
}

void add_robot_option(CLI::App& app, std::optional<std::string>& robot) {
  app.add_option("--robot", robot,
                 "drive this MJCF robot file in MuJoCo (docs/mujoco.md; overrides the "
                 "scenario's plant)");
}

std::vector<std::string> arguments_of(int argc, char** argv) {
  return std::vector<std::string>(argv + 1, argv + argc);
}

}  // namespace anpc::cli
