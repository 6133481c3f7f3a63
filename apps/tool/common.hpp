#pragma once
// What the commands share: the robot file, the output folder, the trajectory, the warnings.

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "anpc/control/motion_limits.hpp"
#include "anpc/sim/closed_loop.hpp"
#include "anpc/sim/scenario.hpp"

namespace anpc::tool {

/// A value a run does not have, such as the loss time of a run that was not lost.
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// Makes `s` drive the MJCF robot file at `path` in MuJoCo (--robot); throws io::InputError
/// naming the flag and the file.
void use_robot_file(sim::Scenario& s, const std::string& path);

/// Checks, before any work, that a command can write into the folder `dir` (named `flag` in the
/// message, e.g. "--out"): it is a folder or can be made one, and a file can be written in it.
/// Leaves nothing behind; throws io::InputError, e.g. "--out x.csv: is a file, not a folder".
void check_output_dir(const std::filesystem::path& dir, const std::string& flag = "--out");

/// A run owns its output folder: before writing, a command removes what an earlier run of it left
/// in `dir` that this run may not rewrite (a report or figures after --no-plots, a model the run
/// does not need, a scenario file of a longer list), so that every file of its kind there is
/// this run's. Each of `outputs` is a path in `dir`; a `*` in its last part matches any text
/// (`figures/*.svg`). Files the command never writes (the user's, another command's) are kept.
void clear_outputs(const std::filesystem::path& dir,
                   std::initializer_list<std::string_view> outputs);
/// The figures of a run in OUT/figures (gnuplot's SVG and PNG, MuJoCo's frames), for clear_outputs.
inline constexpr std::string_view kFigureSvgs = "figures/*.svg";
inline constexpr std::string_view kFigurePngs = "figures/*.png";

/// The reference trajectory of a scenario (loading a CSV file when it names one).
[[nodiscard]] std::unique_ptr<trajectory::Trajectory> load_trajectory(const sim::Scenario& s);

/// Thrown by a command after it wrote its outputs when a run lost the robot (sim::TrackingLoss):
/// the CLI prints what() on stderr and exits with code 3.
class RunLost : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Warnings on stderr about a run whose numbers need a caveat: wheel slip, more than a fifth of
/// the steps on the optimiser's iteration limit, and (given the controller's `motion` limits) a
/// peak speed more than kSpeedLimitTolerance above the speed limit, which the limits hold only
/// through the controller's nominal model (docs/control.md). `what` names the run.
void warn_about_run(const sim::Metrics& m, const std::string& what,
                    const control::MotionLimits* motion = nullptr);
/// How far above its speed limit a run's peak speed goes before warn_about_run says so.
inline constexpr double kSpeedLimitTolerance = 0.01;
/// The run's peak speed is more than kSpeedLimitTolerance above the limit of `motion`.
[[nodiscard]] bool speed_limit_exceeded(const sim::Metrics& m, const control::MotionLimits& motion);

/// The reversals and peak speed as one phrase, e.g. "velocity reversals 0 over the run (0 after
/// 10 s), peak speed 0.50 m/s (1.9x the reference's)".
[[nodiscard]] std::string motion_summary(const sim::Metrics& m, double transient_s);

}  // namespace anpc::tool
