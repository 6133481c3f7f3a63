#include "tool/common.hpp"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <vector>

#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/scenario_yaml.hpp"

namespace anpc::tool {

void use_robot_file(sim::Scenario& s, const std::string& path) {
  try {
    sim::use_mujoco_robot(s, io::read_mujoco_robot(path, "--robot"));
  } catch (const std::invalid_argument& e) {
    throw io::input_error("--robot", "", e.what());
  }
}

void check_output_dir(const std::filesystem::path& dir, const std::string& flag) {
  namespace fs = std::filesystem;
  const auto problem = [&](const std::string& what) {
    return io::InputError(flag + " " + dir.string() + ": " + what);
  };
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw problem("is a file, not a folder");
  // The folders the check makes, deepest first, removed again after it.
  std::vector<fs::path> made;
  for (fs::path p = dir; !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
    made.push_back(p);
    if (p == p.parent_path()) break;
  }
  const auto remove_made = [&made] {
    std::error_code ignored;
    for (const auto& p : made) fs::remove(p, ignored);
  };
  fs::create_directories(dir, ec);
  if (ec) {
    remove_made();
    throw problem("cannot create the folder (" + ec.message() + ")");
  }
  const fs::path probe = dir / (".anpc-write-check-" + std::to_string(::getpid()));
  std::FILE* file = std::fopen(probe.c_str(), "w");
  const int error = errno;
  if (file != nullptr) std::fclose(file);
  fs::remove(probe, ec);
  remove_made();
  if (file == nullptr)
    throw problem(std::string("cannot write in the folder (") + std::strerror(error) + ")");
}

void clear_outputs(const std::filesystem::path& dir,
                   std::initializer_list<std::string_view> outputs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const std::string_view output : outputs) {
    const fs::path pattern(output);
    const std::string name = pattern.filename().string();
    const std::size_t star = name.find('*');
    if (star == std::string::npos) {
      if (fs::is_regular_file(dir / pattern, ec)) fs::remove(dir / pattern, ec);
      continue;
    }
    const std::string prefix = name.substr(0, star);
    const std::string suffix = name.substr(star + 1);
    std::vector<fs::path> matches;
    for (const auto& entry : fs::directory_iterator(dir / pattern.parent_path(), ec)) {
      const std::string file = entry.path().filename().string();
      if (entry.is_regular_file(ec) && file.size() >= prefix.size() + suffix.size() &&
          file.starts_with(prefix) && file.ends_with(suffix)) {
        matches.push_back(entry.path());
      }
    }
    for (const auto& path : matches) fs::remove(path, ec);
  }
}

std::unique_ptr<trajectory::Trajectory> load_trajectory(const sim::Scenario& s) {
  if (s.trajectory.kind == sim::TrajectorySpec::Kind::File) {
    return std::make_unique<trajectory::Sampled>(io::read_trajectory_file(s.trajectory.file));
  }
  return sim::make_trajectory(s.trajectory);
}

bool speed_limit_exceeded(const sim::Metrics& m, const control::MotionLimits& motion) {
  return std::isfinite(motion.max_speed_mps) &&
         m.peak_speed_mps > motion.max_speed_mps * (1.0 + kSpeedLimitTolerance);
}

void warn_about_run(const sim::Metrics& m, const std::string& what,
                    const control::MotionLimits* motion) {
  if (motion != nullptr && speed_limit_exceeded(m, *motion)) {
    std::fprintf(stderr,
                 "warning: %s: the robot reached %.3g m/s, %.0f %% above the speed limit of "
                 "%.3g m/s: the limits hold the speed predicted from the nominal model and the "
                 "pose estimate, which this robot outran (docs/control.md, \"Speed limits\")\n",
                 what.c_str(), m.peak_speed_mps,
                 100.0 * (m.peak_speed_mps / motion->max_speed_mps - 1.0), motion->max_speed_mps);
  }
  if (m.wheel_slip_samples > 0) {
    std::fprintf(stderr,
                 "warning: %s: the wheels slipped in %d of %d samples (peak slip speed %.3g m/s): "
                 "the torques exceed what the tyres carry (lower the torque limits)\n",
                 what.c_str(), m.wheel_slip_samples, m.samples, m.peak_slip_speed_mps);
  }
  if (m.max_iterations_fraction() > 0.2) {
    std::fprintf(stderr,
                 "warning: %s: %d of %d steps stopped on the optimiser's iteration limit: the "
                 "optimiser did not converge there (raise --max-iterations or check the "
                 "weights)\n",
                 what.c_str(), m.status_counts[static_cast<std::size_t>(Status::MaxIterations)],
                 m.samples);
  }
}

std::string motion_summary(const sim::Metrics& m, double transient_s) {
  char text[256];
  std::snprintf(
      text, sizeof text,
      "velocity reversals %d over the run (%d after %g s), peak speed %.2f m/s (%.2gx "
      "the reference's)",
      m.velocity_reversals_whole_run, m.velocity_reversals_after_transient, transient_s,
      m.peak_speed_mps,
      m.reference_peak_speed_mps > 0 ? m.peak_speed_mps / m.reference_peak_speed_mps : 0.0);
  return text;
}

}  // namespace anpc::tool
