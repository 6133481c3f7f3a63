#pragma once
// Options shared by the commands, and how they override a scenario.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "anpc/sim/closed_loop.hpp"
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

/// Makes `s` drive the MJCF robot file at `path` in MuJoCo (--robot); throws io::InputError
/// naming the flag and the file.
void use_robot_file(sim::Scenario& s, const std::string& path);
/// Adds --robot FILE.xml to a command.
void add_robot_option(CLI::App& app, std::optional<std::string>& robot);

/// Checks, before any work, that a command can write into the folder `dir` (named `flag` in the
/// message, e.g. "--out"): it is a folder or can be made one, and a file can be written in it.
/// Leaves nothing behind; throws io::InputError, e.g. "--out x.csv: is a file, not a folder".
void check_output_dir(const std::filesystem::path& dir, const std::string& flag = "--out");

/// The reference trajectory of a scenario (loading a CSV file when it names one).
[[nodiscard]] std::unique_ptr<trajectory::Trajectory> load_trajectory(const sim::Scenario& s);

/// Thrown by a command after it wrote its outputs when a run lost the robot (sim::TrackingLoss):
/// the CLI prints what() on stderr and exits with code 3.
class RunLost : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Warnings on stderr about a run whose numbers need a caveat: more than a fifth of the steps on
/// the optimiser's iteration limit. `what` names the run.
void warn_about_run(const sim::Metrics& m, const std::string& what);

/// The reversals and peak speed as one phrase, e.g. "velocity reversals 0 over the run (0 after
/// 10 s), peak speed 0.50 m/s (1.9x the reference's)".
[[nodiscard]] std::string motion_summary(const sim::Metrics& m, double transient_s);

/// The arguments as strings, for the run record.
[[nodiscard]] std::vector<std::string> arguments_of(int argc, char** argv);

}  // namespace anpc::cli
