#pragma once
// What the reports of `track` runs (through `anpc plot`) and of `reproduce` are built from: the
// setup read from a run record, the rows of the results table, the animations.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "anpc/plant/mujoco_plant.hpp"
#include "anpc/sim/closed_loop.hpp"
#include "plot/gnuplot.hpp"
#include "report/html_report.hpp"

namespace anpc::tool {

/// The setup lines of a report from a run record (run.json): version, command, seed, plant,
/// sampling, disturbance, networks, controller.
[[nodiscard]] std::vector<std::pair<std::string, std::string>> report_setup(
    const nlohmann::json& record);

/// A results row: the paper's MSE looked up for the scenario's name and N.
[[nodiscard]] report::ResultRow result_row(const std::string& scenario, int horizon,
                                           std::uint64_t seed, double transient_s,
                                           const sim::Metrics& metrics,
                                           const nlohmann::json& settings);

/// An animation of a run on the plant of `scenario_json` (the scenario as run.json records it).
[[nodiscard]] report::Animation animation_of(const std::string& id, const std::string& title,
                                             const std::vector<sim::SampleRecord>& samples,
                                             const nlohmann::json& scenario_json);

/// Renders figures into `dir` on the machine's cores; returns their names.
std::vector<std::string> render_parallel(const std::vector<plot::Figure>& figures,
                                         const std::filesystem::path& dir);

/// Pictures of the robot of `robot_file` in MuJoCo at evenly spaced times of the run
/// (report/mujoco_frames.hpp) into FIGURES_DIR/mujoco_frame_KK.png, and their strip for the
/// report, shown after the path figure. When they cannot be drawn (no OSMesa, no OpenGL), one
/// line "warning: no MuJoCo frames: WHY" on stderr and none: a run does not fail for its
/// pictures. Either way no picture of an earlier drawing stays in the folder.
std::optional<report::FrameStrip> write_mujoco_frames(const std::filesystem::path& figures_dir,
                                                      const std::vector<sim::SampleRecord>& samples,
                                                      const plant::MujocoSettings& robot_file);

/// The plant a run record (run.json) names, with its robot file read again when it is MuJoCo's;
/// throws io::InputError when that file cannot be read.
[[nodiscard]] plant::EngineSettings engine_of_record(const nlohmann::json& record);

/// A track run's figures into DIR/figures (with pictures of the robot when `engine` is MuJoCo)
/// and, when `with_report`, DIR/report.html; what `anpc plot` does for a track folder. Returns
/// the names of the figures (not the pictures).
std::vector<std::string> write_track_outputs(const std::filesystem::path& dir,
                                             const std::vector<sim::SampleRecord>& samples,
                                             const nlohmann::json& record, bool with_report,
                                             const plant::EngineSettings& engine);

}  // namespace anpc::tool
