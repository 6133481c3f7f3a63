#pragma once
// Run metrics and trajectories in the files users read: metrics.json and trajectory.csv.

#include <nlohmann/json.hpp>

#include "anpc/sim/closed_loop.hpp"
#include "io/csv.hpp"

namespace anpc::cli {

[[nodiscard]] nlohmann::json pose_json(const Pose& p);
[[nodiscard]] nlohmann::json metrics_to_json(const sim::Metrics& m, double transient_s);
/// One row per sample: t, reference, true state, measurement, torques, errors, status.
[[nodiscard]] io::CsvText trajectory_csv(const std::vector<sim::SampleRecord>& samples);

}  // namespace anpc::cli
