#pragma once
// Options shared by the commands, and how they override a scenario.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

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
  std::string out;

  /// Adds --scenario, --seed, --duration, --ts, --disturbance, --out (and --trajectory when
  /// `with_trajectory`).
  void add_to(CLI::App& app, const std::string& default_out, bool with_trajectory);
  /// The scenario file (or built-in) with the flags applied; throws io::InputError.
  [[nodiscard]] sim::Scenario resolve(const sim::Scenario& fallback) const;
};

/// The reference trajectory of a scenario (loading a CSV file when it names one).
[[nodiscard]] std::unique_ptr<trajectory::Trajectory> load_trajectory(const sim::Scenario& s);

/// The arguments as strings, for the run record.
[[nodiscard]] std::vector<std::string> arguments_of(int argc, char** argv);

}  // namespace anpc::cli
