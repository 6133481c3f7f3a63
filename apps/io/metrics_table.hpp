#pragma once
// A run's metrics in the files: metrics.json, and the metric columns every table of runs
// (compare.csv, sweep.csv, study.csv) ends with, written and read back through the one table of
// the figures, sim::metric_columns().

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "anpc/sim/closed_loop.hpp"
#include "io/table.hpp"

namespace anpc::io {

/// metrics.json: every figure of sim::metric_columns() at its place, the transient it was
/// measured after, and, for a lost run, what happened in one sentence (`tracking_lost`).
[[nodiscard]] nlohmann::json metrics_to_json(const sim::Metrics& m, double transient_s);

/// The names of sim::metric_columns(), the columns every table of runs (compare.csv, sweep.csv,
/// study.csv) ends with, and a run's values of them.
[[nodiscard]] const std::vector<std::string>& metric_names();
[[nodiscard]] std::vector<double> metric_values(const sim::Metrics& m);
/// A run's metrics from its values of metric_names() (`value(i)` for column i; the derived ones
/// are not read). Throws InputError naming `file`, the column and `line` when a value is not
/// one its column takes, or when the loss's time and reason disagree.
[[nodiscard]] sim::Metrics metrics_from_values(const std::function<double(std::size_t)>& value,
                                               const std::string& file, std::size_t line);
/// Every row's metrics of a table that has the metric columns (metrics_from_values).
[[nodiscard]] std::vector<sim::Metrics> read_metrics(const Table& table, const std::string& file);

}  // namespace anpc::io
