#pragma once
// Pictures of a run's robot in MuJoCo, for the report: MuJoCo's own renderer (mjv_ builds the
// scene, mjr_ draws it) into an OSMesa context, offscreen in memory (no display, no X), each
// picture encoded as PNG by libpng. The tool draws them; the library only gives its plant's
// model and data (plant/mujoco_plant.hpp).

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "anpc/plant/mujoco_plant.hpp"
#include "anpc/sim/closed_loop.hpp"
#include "report/html_report.hpp"

namespace anpc::report {

struct FrameSettings {
  int count = 8;       ///< pictures at evenly spaced times (fewer when the run is shorter)
  int width_px = 320;  ///< small, so that the page stays light
  int height_px = 240;
  double distance_m = 0.8;       ///< camera to the robot: about 0.8 m of floor across a picture
  double elevation_deg = -60.0;  ///< looking down at the robot, at a slant that shows its height
};

/// Why no picture could be drawn: no OSMesa in the build or at run time, no OpenGL context, or
/// MuJoCo's renderer reported an error (its message).
class FrameError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Whether this build can draw pictures (it found OSMesa and libpng).
[[nodiscard]] bool mujoco_frames_available();

/// settings.count pictures at evenly spaced times over `samples` (the sample nearest to each
/// time): the robot of `robot_file` placed at that sample's pose, at rest (MujocoPlant::reset).
/// The camera follows the robot at a fixed azimuth, so that world +x is to the right and +y up in
/// every picture, as in the path figure. On the floor: the reference path (grey), the path so far
/// (blue) and the reference point at that time (green), the colours of the report's animation.
/// Throws FrameError when pictures cannot be drawn, std::invalid_argument for a bad robot file.
/// One drawing at a time in the process (MuJoCo's error handler is a global).
[[nodiscard]] std::vector<Frame> render_mujoco_frames(const plant::MujocoSettings& robot_file,
                                                      const std::vector<sim::SampleRecord>& samples,
                                                      const FrameSettings& settings = {});

/// PNG bytes (8-bit RGB) of `rgb`: height_px rows of width_px pixels, top row first. Throws
/// FrameError (libpng's message) when libpng cannot encode it.
[[nodiscard]] std::string encode_png(std::span<const std::uint8_t> rgb, int width_px,
                                     int height_px);

}  // namespace anpc::report
