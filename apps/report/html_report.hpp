#pragma once
// report.html: one self-contained page (inline CSS and script, figures as data: URIs, the runs as
// a JSON blob) that opens from disk without a network. It shows the setup, the table of our MSE
// beside the paper's, every figure, and an animation of each tracking run: the robot as an
// oriented body with two wheels moving along its path over the reference, with play/pause and a
// time slider. Stable element ids per run: anim-ID (the svg), robot-ID (the robot's group, whose
// transform attribute moves), slider-ID, play-ID, time-ID; figures: fig-NAME. A strip of pictures
// (e.g. the robot in MuJoCo): frames-ID, each picture frame-ID-K (K = 00, 01, ...).

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "anpc/core/types.hpp"
#include "anpc/sim/closed_loop.hpp"

namespace anpc::report {

struct Figure {
  std::string name;  ///< file stem; the element id is fig-NAME
  std::string caption;
  std::filesystem::path svg;  ///< the figure file to inline
};

struct Animation {
  std::string id;  ///< e.g. lemniscate-n5
  std::string title;
  std::vector<sim::SampleRecord> samples;
  double axle_length_m = 0.105;   ///< distance between the wheels
  double wheel_radius_m = 0.033;  ///< for the wheels' size and their marks
};

/// A picture of a run at one time, e.g. the robot in MuJoCo (report/mujoco_frames.hpp).
struct Frame {
  double t_s = 0.0;
  std::string png;  ///< the PNG file's bytes, inlined as a data: URI
  int width_px = 0;
  int height_px = 0;
};

/// Pictures side by side, each captioned with its time, shown after a figure.
struct FrameStrip {
  std::string id;  ///< the element id is frames-ID
  std::string caption;
  std::string after_figure;  ///< the figure (its name) it follows; first of the figures if none
  std::vector<Frame> frames;
};

/// One row of the results table (and of results.json).
struct ResultRow {
  std::string scenario;
  int horizon = 0;
  std::uint64_t seed = 0;
  double transient_s = 0.0;
  sim::Metrics metrics;
  std::optional<Pose> paper_mse;  ///< the paper's figure, when it reports this case
  nlohmann::json settings;        ///< the controller's settings
};

/// A table of text (e.g. a study's summary): rows of cells under a heading; `strong[i]` marks row
/// i (a winner) in bold.
struct Table {
  std::string id;  ///< the element id
  std::string heading;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<bool> strong;
};

struct Document {
  std::string title;
  /// label, value: plain text, or "key\tvalue" lines drawn as a table of settings
  std::vector<std::pair<std::string, std::string>> setup;
  std::vector<ResultRow> results;  ///< the table beside the paper's, when not empty
  std::vector<Table> tables;       ///< after it
  std::vector<Figure> figures;
  std::vector<FrameStrip> frame_strips;  ///< among the figures
  std::vector<Animation> animations;
  std::string notes;  ///< plain text under the table (may be empty)
};

/// The page. Throws io::InputError when a figure file cannot be read.
[[nodiscard]] std::string render_html(const Document& document);

/// A row as results.json records it: its metrics as metrics.json has them, the case, N, seed
/// and settings, the paper's MSE and the ratio of ours to it.
[[nodiscard]] nlohmann::json result_json(const ResultRow& row);

/// Standard base64 of `bytes` (for data: URIs).
[[nodiscard]] std::string base64(const std::string& bytes);

}  // namespace anpc::report
