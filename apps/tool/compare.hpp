#pragma once
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "anpc/sim/scenario.hpp"
#include "plot/gnuplot.hpp"

namespace anpc::tool {

/// One run of a comparison: compare.csv's row, its numbers in compare_columns()[2..].
struct CompareRow {
  std::string scenario, controller;
  std::vector<double> values;
};

/// What `anpc compare` computes (`anpc.compare` in Python).
struct Comparison {
  std::vector<sim::Scenario> scenarios;  ///< resolved, with the seed
  std::vector<CompareRow> rows;
  std::string csv;                     ///< compare.csv
  std::string markdown;                ///< compare.md
  nlohmann::json runs;                 ///< compare.json's "runs": each run's metrics and controller
  std::vector<std::string> lost_runs;  ///< "scenario / controller: why"
  std::vector<plot::Figure> figures;
};

/// compare.csv's header.
[[nodiscard]] const std::vector<std::string>& compare_columns();

/// Every controller on each scenario (built-in names or files), `seed` overriding theirs, each
/// scenario passed through `adjust` after it is read (the CLI's --robot, Python's plant); tells
/// `progress` "scenario / controller" before each run. Throws io::InputError.
[[nodiscard]] Comparison run_compare(const std::vector<std::string>& scenarios,
                                     const std::optional<std::uint64_t>& seed,
                                     const std::function<void(const std::string&)>& progress = {},
                                     const std::function<void(sim::Scenario&)>& adjust = {});
}  // namespace anpc::tool
