#include "tool/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "anpc/recipe/options.hpp"
#include "io/controller_yaml.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/metrics_table.hpp"
#include "io/number_text.hpp"
#include "io/table.hpp"
#include "plot/track_figures.hpp"
#include "tool/common.hpp"
#include "tool/metrics_json.hpp"
#include "tool/parallel.hpp"
#include "tool/progress.hpp"
#include "tool/run_record.hpp"

namespace anpc::tool {

namespace {

const std::vector<std::string>& numeric_columns() {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> c{"q", "r", "N", "seed"};
    for (const auto& name : io::metric_names()) c.push_back(name);
    return c;
  }();
  return columns;
}

// The `horizon` option (recipe/options.hpp): its range is N's.
const recipe::Option<ControllerSpec>& horizon_option() {
  for (const auto& o : recipe::controller_options()) {
    if (o.key == "horizon") return o;
  }
  throw std::logic_error("no horizon option");
}

// The mean position MSE (e_x + e_y) over the seeds, per (N, the other weight) and weight.
using Curve = std::map<double, std::pair<double, int>>;

plot::Figure mse_figure(const std::vector<SweepRow>& rows, bool against_q) {
  std::map<std::pair<int, double>, Curve> curves;  // (N, the other weight) -> x -> (sum, count)
  for (const auto& row : rows) {
    const double x = against_q ? row.q : row.r;
    const double other = against_q ? row.r : row.q;
    auto& point = curves[{row.horizon, other}][x];
    point.first += row.metrics.mse.x() + row.metrics.mse.y();
    ++point.second;
  }
  const bool several_horizons =
      curves.size() > 1 && curves.begin()->first.first != std::prev(curves.end())->first.first;
  plot::Figure f{against_q ? "sweep_mse_vs_q" : "sweep_mse_vs_r",
                 against_q ? "MSE of the position against Q (fig. 10)"
                           : "MSE of the position against R (fig. 10)",
                 against_q ? "log10 Q [Q in 1/m^2]" : "log10 R [R in 1/(N m)^2]",
                 "log10 (MSE e_x + MSE e_y) [MSE in m^2]",
                 {}};
  // Curves of one N that differ by less than a line's width lie on top of each other: then a lower
  // panel draws each one's difference from their mean at each weight.
  std::map<std::pair<int, double>, std::pair<double, int>> mean_over_curves;  // (N, x)
  for (const auto& [key, curve] : curves) {
    for (const auto& [x, point] : curve) {
      auto& m = mean_over_curves[{key.first, x}];
      m.first += point.first / point.second;
      ++m.second;
    }
  }
  std::vector<plot::Series> differences;
  std::map<std::pair<int, double>, std::pair<double, double>> spread;  // (N, x) -> (lo, hi) of y
  for (const auto& [key, curve] : curves) {
    std::ostringstream title;
    title << (against_q ? "R = " : "Q = ") << key.second;
    if (several_horizons) title << ", N = " << key.first;
    plot::Series s{title.str(), {}, {}, "linespoints", ""};
    plot::Series d{"", {}, {}, "linespoints", "", 1, static_cast<int>(f.series.size()) + 1};
    for (const auto& [x, point] : curve) {
      if (x <= 0) continue;  // no place on a log axis
      const double mean = point.first / point.second;
      if (!(mean > 0) || !std::isfinite(mean)) continue;
      // Log scales: the grid spans decades, and a diverged run's MSE dwarfs the others.
      s.x.push_back(std::log10(x));
      s.y.push_back(std::log10(mean));
      auto [at, fresh] = spread.try_emplace({key.first, s.x.back()}, INFINITY, -INFINITY);
      at->second = {std::min(at->second.first, s.y.back()),
                    std::max(at->second.second, s.y.back())};
      const auto& m = mean_over_curves.at({key.first, x});
      if (m.second > 1) {
        d.x.push_back(std::log10(x));
        d.y.push_back(100.0 * (mean / (m.first / m.second) - 1.0));
      }
    }
    f.series.push_back(std::move(s));
    if (!d.x.empty()) differences.push_back(std::move(d));
  }
  // Only when the curves of an N are within 2 % of the panel's height of each other everywhere.
  double y_lo = INFINITY, y_hi = -INFINITY;
  for (const auto& [at, range] : spread) {
    y_lo = std::min(y_lo, range.first);
    y_hi = std::max(y_hi, range.second);
  }
  bool overlapping = y_hi > y_lo;
  for (const auto& [at, range] : spread) {
    overlapping = overlapping && range.second - range.first <= 0.02 * (y_hi - y_lo);
  }
  if (overlapping && !differences.empty()) {
    f.lower_panel_y_labels = {"difference from the curves' mean [%]"};
    for (auto& d : differences) f.series.push_back(std::move(d));
  }
  return f;
}

}  // namespace

std::vector<Job> sweep_jobs(const sim::Scenario& scenario, const ControllerSpec& spec,
                            const SweepGrid& grid) {
  std::vector<Job> jobs;
  for (std::uint64_t seed : grid.seeds) {
    for (int n : grid.horizon) {
      for (double q : grid.q) {
        for (double r : grid.r) {
          Job job{scenario, spec};
          job.scenario.seed = seed;
          job.spec.kind = ControllerKind::Anpc;
          job.spec.anpc.horizon = n;
          job.spec.anpc.q = q;
          job.spec.anpc.r = r;
          jobs.push_back(std::move(job));
        }
      }
    }
  }
  return jobs;
}

std::vector<SweepRow> run_sweep(const sim::Scenario& scenario, const ControllerSpec& spec,
                                const SweepGrid& grid, IdentifierCache& cache,
                                const BatchProgress& progress) {
  const std::vector<Job> jobs = sweep_jobs(scenario, spec, grid);
  const std::vector<TrackResult> results = run_batch(jobs, cache, progress);
  std::vector<SweepRow> rows;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const auto& a = jobs[i].spec.anpc;
    rows.push_back({jobs[i].scenario.name, a.q, a.r, a.horizon, jobs[i].scenario.seed,
                    results[i].run.metrics});
  }
  return rows;
}

std::vector<double> sweep_values(const SweepRow& row) {
  std::vector<double> v{row.q, row.r, static_cast<double>(row.horizon),
                        static_cast<double>(row.seed)};
  for (double x : io::metric_values(row.metrics)) v.push_back(x);
  return v;
}

const std::vector<std::string>& sweep_columns() { return numeric_columns(); }

SweepGrid complete_grid(SweepGrid grid, const sim::Scenario& scenario, const ControllerSpec& spec) {
  if (grid.horizon.empty()) {
    // The spec's horizon, in steps: a horizon in seconds (0 steps) resolved for the scenario.
    ControllerSpec resolved = spec;
    resolved.horizon_to_limits = false;
    resolved.apply_scenario(scenario);
    grid.horizon = {resolved.anpc.horizon};
  }
  if (grid.seeds.empty()) grid.seeds = {scenario.seed};
  if (grid.q.empty() || grid.r.empty()) throw io::InputError("sweep: --q and --r need values");
  return grid;
}

std::string sweep_csv(const std::vector<SweepRow>& rows) {
  io::CsvText numbers(numeric_columns());
  for (const auto& row : rows) {
    numbers.row(sweep_values(row));
  }
  // CsvText holds numbers: the scenario's name goes in front of each line.
  std::istringstream lines(numbers.str());
  std::string line, out;
  std::getline(lines, line);
  out += "scenario," + line + "\n";
  for (const auto& row : rows) {
    std::getline(lines, line);
    out += row.scenario + "," + line + "\n";
  }
  return out;
}

std::vector<SweepRow> read_sweep_csv(const std::filesystem::path& path) {
  const io::Table t = io::Table::read(path);
  std::map<std::string, std::vector<double>> c;
  for (const char* name : {"q", "r", "N", "seed"}) c[name] = t.numbers(name);
  const auto names = t.text("scenario");
  std::vector<sim::Metrics> metrics = io::read_metrics(t, path.string());
  std::vector<SweepRow> rows(t.rows());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    SweepRow& row = rows[i];
    row.scenario = names[i];
    row.q = c["q"][i];
    row.r = c["r"][i];
    const auto whole = [&](const char* column, double most) {
      const double v = c[column][i];
      if (!(v >= 0 && v <= most) || v != std::floor(v)) {
        throw io::input_error(path.string(), column,
                              "line " + std::to_string(i + 2) +
                                  ": expected a whole number in [0, " + io::number_text(most) +
                                  "], got " + io::number_text(v));
      }
      return v;
    };
    row.horizon = static_cast<int>(whole("N", horizon_option().max));
    // Seeds of up to 2^53, the whole numbers a double holds exactly.
    row.seed = static_cast<std::uint64_t>(whole("seed", 9007199254740992.0));
    row.metrics = std::move(metrics[i]);
  }
  return rows;
}

std::vector<plot::Figure> sweep_figures(const std::vector<SweepRow>& rows) {
  return {mse_figure(rows, true), mse_figure(rows, false)};
}

}  // namespace anpc::tool
