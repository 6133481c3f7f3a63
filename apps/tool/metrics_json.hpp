#pragma once
// Run metrics and trajectories in the files users read: metrics.json and trajectory.csv.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "anpc/sim/closed_loop.hpp"
#include "io/csv.hpp"

namespace anpc::tool {

[[nodiscard]] nlohmann::json pose_json(const Pose& p);
/// A run's loss as run.json records it ({t_s, reason, position_error_m, bound_m}, or null), and
/// back; throws io::InputError on an unknown reason.
[[nodiscard]] nlohmann::json loss_to_json(const std::optional<sim::TrackingLoss>& loss);
[[nodiscard]] std::optional<sim::TrackingLoss> loss_from_json(const nlohmann::json& j,
                                                              const std::string& file);
/// The columns of trajectory.csv, and one sample's values of them: t, reference, true state,
/// measurement, torques, errors, status.
[[nodiscard]] const std::vector<std::string>& trajectory_columns();
[[nodiscard]] std::vector<double> trajectory_row(const sim::SampleRecord& r);
/// One row per sample (trajectory_row).
[[nodiscard]] io::CsvText trajectory_csv(const std::vector<sim::SampleRecord>& samples);

/// The samples of a trajectory.csv written by trajectory_csv (every column trajectory_csv writes).
[[nodiscard]] std::vector<sim::SampleRecord> read_trajectory_csv(const std::filesystem::path& path);

}  // namespace anpc::tool
