#pragma once
// CSV input (libcsv) and output, and files written atomically.

#include <filesystem>
#include <string>
#include <vector>

#include "anpc/core/types.hpp"
#include "anpc/trajectory/trajectory.hpp"

namespace anpc::io {

/// A torque schedule: torque[i] is applied from t[i] until t[i+1].
struct TorqueSchedule {
  std::vector<double> t_s;
  std::vector<Torques> torque;
  /// The torque in force at time t (held; before the first row, the first row's).
  [[nodiscard]] Torques at(double t) const;
};

/// Reads `t,tau_r,tau_l` (header required, other columns ignored). Throws InputError naming the
/// file, the line and the column on a missing column, a value that is not a finite number, or a
/// time that does not increase.
[[nodiscard]] TorqueSchedule read_torque_file(const std::string& path);

/// Reads `t,x,y` and optional `theta` into a sampled trajectory. Same checks as above.
[[nodiscard]] trajectory::Sampled read_trajectory_file(const std::string& path);

/// A log of a robot's run (`anpc identify --log`, docs/identification.md): at each row's time t,
/// the pose as measured and the torques then applied and held until the next row.
struct PoseLog {
  double sample_time_s = 0.0;  ///< the rows' mean spacing
  std::vector<double> t_s;
  std::vector<Torques> torque;  ///< (tau_r, tau_l) [N m]
  std::vector<Pose> pose;       ///< (x, y, theta), theta made continuous
  /// (right, left) wheel speeds [rad/s], when the log has them; else empty.
  std::vector<Eigen::Vector2d> wheel_speeds;
};

/// The spacing of a log's rows may depart from their mean by this share at most.
inline constexpr double kLogSampleTimeTolerance = 0.01;

/// Reads a log: columns `t,tau_r,tau_l,x,y,theta`, optional `wheel_speed_r,wheel_speed_l`; a
/// trajectory.csv of `anpc track` reads as one, its pose from `x_measured,y_measured,
/// theta_measured` (what the sensor gave) when it has them. Throws InputError naming the file
/// and the line on a missing column, a value that is not a finite number, a time that does not
/// increase, or a row spacing more than kLogSampleTimeTolerance from the mean.
[[nodiscard]] PoseLog read_log_file(const std::string& path);

/// Writes `content` to `path` through a temporary file in the same folder and a rename, so that
/// a reader never sees a half-written file. Throws InputError when the folder is not writable.
void write_file_atomically(const std::filesystem::path& path, const std::string& content);

/// Creates the output folder (and parents); throws InputError when that fails.
void make_output_dir(const std::filesystem::path& dir);

/// The column names of a pose quantity: PREFIX_x, PREFIX_y, PREFIX_theta.
[[nodiscard]] std::vector<std::string> pose_columns(const std::string& prefix);

/// Builds CSV text with a header; numbers are written in the shortest form that reads back
/// exactly.
class CsvText {
 public:
  explicit CsvText(const std::vector<std::string>& columns);
  CsvText& row(std::initializer_list<double> values);
  CsvText& row(const std::vector<double>& values);
  /// A row whose first columns are text (names without commas or quotes), then numbers.
  CsvText& row(const std::vector<std::string>& text, const std::vector<double>& values);
  [[nodiscard]] const std::string& str() const { return text_; }

 private:
  std::size_t columns_;
  std::string text_;
};

}  // namespace anpc::io
