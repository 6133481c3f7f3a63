#pragma once
// The one table of a run's figures: each figure of sim::Metrics once, with its name, its place in
// metrics.json, its unit, what it is, and how to read and set it. Every writer and reader of the
// metrics (metrics.json, the report, the CSVs of compare, sweep and study, Python) loops over it,
// so that a metric added here appears in all of them.

#include <initializer_list>
#include <span>
#include <string_view>
#include <vector>

#include "anpc/sim/closed_loop.hpp"

namespace anpc::sim {

/// How a figure is held: what values it takes, and how metrics.json writes it.
enum class MetricKind {
  Real,        ///< a number; metrics.json writes a non-finite one as null
  Count,       ///< a whole number in [0, kMaxCount]; metrics.json writes an integer
  Optional,    ///< a finite number, or NaN where there is none (null in metrics.json)
  LossReason,  ///< a LossReason's code, NaN for a run not lost; its name in metrics.json
};
/// The largest count a file may give (a run's samples, statuses, reversals).
inline constexpr double kMaxCount = 1e9;

struct MetricColumn {
  /// The column of compare.csv, sweep.csv and study.csv, and the key of Python's tables.
  std::string_view name;
  /// Its place in metrics.json, a JSON pointer ("/rms_after_transient/x").
  std::string_view json_pointer;
  std::string_view unit;  ///< SI; "1" for a count or a fraction, "" for a code
  std::string_view what;  ///< one phrase, for the docs and the report's headings
  MetricKind kind = MetricKind::Real;
  double (*get)(const Metrics&) = nullptr;
  /// Sets the figure from the value `get` gives; null for a figure derived from the others.
  void (*set)(Metrics&, double) = nullptr;
  /// A wall-clock time: the only figures that differ between two runs of the same thing.
  bool wall_clock = false;
  /// Whether `value` is one this figure takes (a whole number for a count, a known code).
  [[nodiscard]] bool accepts(double value) const;
};

/// Every figure, in the order the CSVs write them.
[[nodiscard]] std::span<const MetricColumn> metric_columns();
/// The figure named `name` (MetricColumn::name), or null.
[[nodiscard]] const MetricColumn* find_metric(std::string_view name);
/// The figure named `name`, which must be one: throws std::out_of_range otherwise (a name
/// written in code, not read from a file).
[[nodiscard]] const MetricColumn& metric(std::string_view name);
/// The figures named `names`, in their order (a table's selection; metric() for each).
[[nodiscard]] std::vector<const MetricColumn*> metrics_named(
    std::initializer_list<std::string_view> names);
/// "real", "count", "optional", "loss_reason".
[[nodiscard]] std::string_view to_string(MetricKind kind);

}  // namespace anpc::sim
