#pragma once
// The flags every command shares, and how they override a scenario.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "anpc/sim/scenario.hpp"

namespace anpc::cli {

struct ScenarioOptions {
  std::string scenario;  ///< file, or a built-in name
  std::optional<std::uint64_t> seed;
  std::optional<double> duration_s;
  std::optional<double> sample_time_s;
  std::optional<std::string> disturbance;  ///< none | paper
  std::optional<std::string> trajectory;   ///< name or CSV file
  std::optional<std::string> estimator;    ///< auto | none | ekf
  std::optional<std::string> robot;        ///< an MJCF robot file to drive in MuJoCo
  std::string out;

  /// Adds --scenario, --seed, --duration, --ts, --disturbance, --estimator, --robot, --out (and
  /// --trajectory when `with_trajectory`).
  void add_to(CLI::App& app, const std::string& default_out, bool with_trajectory);
  /// The scenario file (or built-in) with the flags applied; throws io::InputError.
  [[nodiscard]] sim::Scenario resolve(const sim::Scenario& fallback) const;
};

/// Adds --robot FILE.xml to a command.
void add_robot_option(CLI::App& app, std::optional<std::string>& robot);

/// The arguments as strings, for the run record.
[[nodiscard]] std::vector<std::string> arguments_of(int argc, char** argv);

}  // namespace anpc::cli
