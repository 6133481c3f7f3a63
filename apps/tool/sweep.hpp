#pragma once
// `anpc sweep`: the predictive controller over a grid of Q, R, N and seeds (the paper's fig. 10).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "anpc/sim/closed_loop.hpp"
#include "plot/gnuplot.hpp"
#include "tool/batch.hpp"

namespace anpc::tool {

struct SweepGrid {
  std::vector<double> q;  ///< [1/m^2]
  std::vector<double> r;  ///< [1/(N m)^2]
  std::vector<int> horizon;
  std::vector<std::uint64_t> seeds;
};

/// One run of the grid and its metrics.
struct SweepRow {
  std::string scenario;
  double q = 0, r = 0;
  int horizon = 0;
  std::uint64_t seed = 0;
  sim::Metrics metrics;
};

/// The runs of the grid on `scenario` with `spec` (Q, R, N and the seed replaced): seeds
/// outermost, then N, Q, R.
[[nodiscard]] std::vector<Job> sweep_jobs(const sim::Scenario& scenario, const ControllerSpec& spec,
                                          const SweepGrid& grid);

/// Runs the grid (in parallel, identifiers shared per seed).
[[nodiscard]] std::vector<SweepRow> run_sweep(const sim::Scenario& scenario,
                                              const ControllerSpec& spec, const SweepGrid& grid,
                                              IdentifierCache& cache,
                                              const BatchProgress& progress);

/// The grid with its defaults: the spec's N and the scenario's seed where it gives none. Throws
/// io::InputError when Q or R has no value.
[[nodiscard]] SweepGrid complete_grid(SweepGrid grid, const sim::Scenario& scenario,
                                      const ControllerSpec& spec);

/// sweep.csv's numeric columns (after the text column `scenario`) and a row's numbers in them.
[[nodiscard]] const std::vector<std::string>& sweep_columns();
[[nodiscard]] std::vector<double> sweep_values(const SweepRow& row);

/// sweep.csv: one row per run.
[[nodiscard]] std::string sweep_csv(const std::vector<SweepRow>& rows);
/// Reads sweep.csv back (throws io::InputError naming the file and column).
[[nodiscard]] std::vector<SweepRow> read_sweep_csv(const std::filesystem::path& path);

/// Fig. 10: log10 of the position MSE (e_x + e_y) against log10 Q, one line per R (and N), and
/// against log10 R, one line per Q; averaged over the seeds.
[[nodiscard]] std::vector<plot::Figure> sweep_figures(const std::vector<SweepRow>& rows);

}  // namespace anpc::tool
