#pragma once
// `anpc study`: every (variation, controller, seed) of a suite file (docs/study.md), each run the
// `anpc track` of its scenario, with the identifiers trained once per plant and seed and shared.
// A study can be cut into shards (--shard K/N, e.g. one per Slurm array task) and the shards
// merged into the same files a single run writes.

#include <cstdint>
#include <filesystem>
#include <functional>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "anpc/sim/scenario.hpp"
#include "plot/gnuplot.hpp"
#include "report/html_report.hpp"
#include "tool/batch.hpp"
#include "tool/controller_spec.hpp"

namespace anpc::tool {

struct StudyVariation {
  std::string name;
  sim::Scenario scenario;
};

struct StudyController {
  std::string name;
  ControllerSpec spec;
};

/// A suite file resolved: the scenarios of its variations, its controllers and its seeds.
struct Suite {
  std::string name;
  std::vector<StudyVariation> variations;
  std::vector<StudyController> controllers;
  std::vector<std::uint64_t> seeds;
};

/// The controllers a suite names without settings of its own, each over `base` (the tuned
/// preset): anpc (neural predictor, the base's adaptation: by default on, behind its dead zone),
/// anpc-adaptive (adaptation on), anpc-offline (adaptation off: the offline weights only),
/// anpc-nominal (the nominal predictor), kanayama and linear-mpc.
[[nodiscard]] std::vector<StudyController> builtin_study_controllers(const ControllerSpec& base);

/// Reads a suite file, given by path or by the name of a built-in suite ("robustness" is
/// configs/suites/robustness.yaml of the tool's install); every error (an unknown key, a duplicate
/// name, a bad scenario key) throws io::InputError naming the file and the key.
[[nodiscard]] Suite load_suite(const std::string& name_or_path);

/// Seeds as a list "1,2,7" or ranges "1-5" (and both: "1-3,9"); throws io::InputError naming
/// `what` otherwise.
[[nodiscard]] std::vector<std::uint64_t> parse_seeds(const std::string& text,
                                                     const std::string& what);

/// Shard `index` (from 0) of `count`: the (variation, seed) groups g = 0, 1, ... (variations
/// outermost) with g % count == index, each with every controller (so the group's identifier is
/// trained in one shard only).
struct Shard {
  int index = 0;
  int count = 1;
};
/// "K/N" with 0 <= K < N; throws io::InputError.
[[nodiscard]] Shard parse_shard(const std::string& text);

/// One run of a study: what it was, and its metrics as study.csv holds them (those of
/// sim::metric_columns(); a loss's detail apart from its time and reason is not kept).
struct StudyRow {
  std::string scenario, controller;
  std::uint64_t seed = 0;
  sim::Metrics metrics;
  [[nodiscard]] bool lost() const { return metrics.lost.has_value(); }
  /// |(e_x, e_y)| RMS after the transient; +inf for a lost run, so that it ranks last.
  [[nodiscard]] double position_rms_after_m() const;
};

/// The (variation, seed) groups a study's shards split: one shard per group runs them one each.
[[nodiscard]] inline int study_groups(const Suite& suite) {
  return static_cast<int>(suite.variations.size() * suite.seeds.size());
}

/// The (variation, controller, seed) runs of `shard`, in the order variations, controllers,
/// seeds; on `threads` threads.
[[nodiscard]] std::vector<StudyRow> run_study(const Suite& suite, const Shard& shard,
                                              unsigned threads, IdentifierCache& cache,
                                              const BatchProgress& progress);

/// study.csv's header: the text columns (study_text: scenario, controller, seed, status), then the
/// metrics (study_values, metric_names()).
[[nodiscard]] const std::vector<std::string>& study_columns();
[[nodiscard]] std::vector<std::string> study_text(const StudyRow& r);
[[nodiscard]] std::vector<double> study_values(const StudyRow& r);

/// study.csv: one row per run (docs/study.md lists the columns).
[[nodiscard]] std::string study_csv(const std::vector<StudyRow>& rows);
/// Reads study.csv back; throws io::InputError naming the file, the line and the column.
[[nodiscard]] std::vector<StudyRow> read_study_csv(const std::filesystem::path& path);
/// A row from study_text's and study_values' values; throws io::InputError naming `file` and
/// `line` where they are not those of a run.
[[nodiscard]] StudyRow study_row_from(const std::vector<std::string>& text,
                                      const std::vector<double>& values, const std::string& file,
                                      std::size_t line);

/// Per (variation, controller): the position RMS after the transient over the seeds.
struct SummaryRow {
  std::string scenario, controller;
  int runs = 0;
  int lost = 0;
  double median_m = 0.0, p90_m = 0.0, worst_m = 0.0;  ///< +inf where lost runs reach them
  int velocity_reversals = 0;                         ///< summed over the runs
  bool winner = false;  ///< fewest lost runs, then the smallest median, then the smallest p90
};
[[nodiscard]] std::vector<SummaryRow> summarise(const Suite& suite,
                                                const std::vector<StudyRow>& rows);
[[nodiscard]] std::string summary_csv(const std::vector<SummaryRow>& rows);
[[nodiscard]] std::string summary_markdown(const Suite& suite, const std::vector<SummaryRow>& rows);

/// The position RMS after the transient [mm] of every run: a box per controller for each
/// variation, lost runs counted above their box.
[[nodiscard]] plot::BoxPlot study_box_plot(const Suite& suite, const std::vector<StudyRow>& rows);
/// The median position RMS after the transient [mm], variation x controller.
[[nodiscard]] plot::HeatMap study_heat_map(const Suite& suite,
                                           const std::vector<SummaryRow>& summary);
/// The summary as the report's table (winners in bold).
[[nodiscard]] report::Table summary_table(const std::vector<SummaryRow>& summary);

/// The rows of all shards in the order run_study gives them; throws io::InputError when a run is
/// missing, repeated, or not of the suite.
[[nodiscard]] std::vector<StudyRow> ordered_rows(const Suite& suite, std::vector<StudyRow> rows);

/// The suite as run.json records it (as it reads back: an infinite limit is null there): what
/// each run was, so that the shards can be checked against each other before they are merged.
[[nodiscard]] nlohmann::json suite_json(const Suite& suite);
/// The names and seeds of a recorded suite (suite_json): what merging, the summary and the
/// figures need. Throws io::InputError naming `file`.
[[nodiscard]] Suite suite_names(const nlohmann::json& j, const std::string& file);
/// A run.json read back; throws io::InputError when it cannot be read or is not JSON.
[[nodiscard]] nlohmann::json read_record(const std::filesystem::path& file);

/// What a study writes besides its tables.
struct StudyOutputs {
  bool plots = true;   ///< the box plot and the heat map in OUT/figures
  bool report = true;  ///< OUT/report.html
};
/// Writes a study's files into `out` from its rows and prints its summary: study.csv, run.json
/// (`record` with the runs and the lost runs), the scenario files (`write_scenarios` into
/// OUT/scenarios), and unless `partial` (a shard) summary.csv, summary.md and the `outputs`.
/// Throws RunLost after writing when a run lost the robot.
void write_study(const std::filesystem::path& out, const Suite& suite,
                 const std::vector<StudyRow>& rows, nlohmann::json record, bool partial,
                 const StudyOutputs& outputs,
                 const std::function<void(const std::filesystem::path&)>& write_scenarios);

}  // namespace anpc::tool
