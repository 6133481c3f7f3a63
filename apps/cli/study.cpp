#include <filesystem>
#include <iostream>
#include <memory>
#include <set>

#include "cli/commands.hpp"
#include "cli/flag_checks.hpp"
#include "io/controller_yaml.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/scenario_yaml.hpp"
#include "tool/common.hpp"
#include "tool/parallel.hpp"
#include "tool/progress.hpp"
#include "tool/run_record.hpp"
#include "tool/study.hpp"

namespace anpc::cli {

using namespace anpc::tool;

namespace {
void add_output_flags(CLI::App& cmd, StudyOutputs& o) {
  cmd.add_flag("--plots,!--no-plots", o.plots,
               "draw the box plot and the heat map into OUT/figures (gnuplot; default on)");
  cmd.add_flag("--report,!--no-report", o.report,
               "write OUT/report.html, one self-contained page with the summary and the figures "
               "(default on)");
}

struct StudyOptions {
  std::string suite = "robustness";
  std::string out = "out/study";
  std::string seeds;
  std::string shard;
  unsigned jobs = 0;
  StudyOutputs outputs;
};

struct MergeOptions {
  std::string out;
  std::vector<std::string> shards;
  StudyOutputs outputs;
};

}  // namespace

std::function<void(const std::vector<std::string>&)> add_study(CLI::App& app) {
  auto options = std::make_shared<StudyOptions>();
  StudyOptions& o = *options;
  CLI::App* cmd = app.add_subcommand(
      "study",
      "Run every (variation, controller, seed) of a suite file (docs/study.md); writes "
      "OUT/study.csv (one row per run), OUT/summary.csv and .md, the figures, OUT/report.html "
      "and OUT/run.json");
  cmd->add_option("--suite", o.suite,
                  "the suite file (YAML), or a built-in suite's name (configs/suites/)")
      ->capture_default_str();
  cmd->add_option("--out", o.out, "output folder")->capture_default_str();
  cmd->add_option("--seeds", o.seeds, "seeds instead of the suite's, e.g. 1-10 or 1,4,9");
  cmd->add_option("--shard", o.shard,
                  "run only shard K of N (K/N, K from 0): every N-th (variation, seed) group, "
                  "e.g. one Slurm array task; `anpc merge` combines the shards");
  cmd->add_option("--jobs,-j", o.jobs, "runs at once (default: the machine's threads)")
      ->check(integer_in(1, 1024));
  add_output_flags(*cmd, o.outputs);

  return [options](const std::vector<std::string>& args) {
    const StudyOptions& opt = *options;
    check_output_dir(opt.out);
    Suite suite = load_suite(opt.suite);
    if (!opt.seeds.empty()) suite.seeds = parse_seeds(opt.seeds, "--seeds");
    const Shard shard = opt.shard.empty() ? Shard{} : parse_shard(opt.shard);
    const unsigned threads = opt.jobs > 0 ? opt.jobs : worker_count();

    IdentifierCache cache;
    ProgressBar bar(std::cerr, stderr_is_tty());
    const std::vector<StudyRow> rows = run_study(
        suite, shard, threads, cache, [&bar](const std::string& stage, int done, int total) {
          bar.update("study: " + stage, done, total, "");
        });
    bar.finish();

    nlohmann::json record = run_record("study", args, suite.variations.front().scenario);
    record["suite"] = suite_json(suite);
    record["suite_file"] = opt.suite;
    record["threads"] = threads;
    const bool partial = !opt.shard.empty();
    if (partial) record["shard"] = {{"index", shard.index}, {"count", shard.count}};
    // Each (variation, controller) as a scenario file: `anpc track --scenario FILE --seed S`
    // repeats the study's run of seed S.
    write_study(opt.out, suite, rows, record, partial, opt.outputs,
                [&suite](const std::filesystem::path& dir) {
                  for (const auto& v : suite.variations) {
                    for (const auto& c : suite.controllers) {
                      write_scenario(dir / (v.name + "." + c.name + ".yaml"), v.scenario,
                                     io::controller_to_json(c.spec));
                    }
                  }
                });
  };
}

std::function<void(const std::vector<std::string>&)> add_merge(CLI::App& app) {
  auto options = std::make_shared<MergeOptions>();
  MergeOptions& o = *options;
  CLI::App* cmd = app.add_subcommand(
      "merge",
      "Combine the folders of the shards 0..N-1 of one study (anpc study --shard K/N) into the "
      "files an unsharded run writes (docs/study.md)");
  cmd->add_option("--out", o.out, "output folder")->required();
  cmd->add_option("shards", o.shards, "the shards' output folders")->required();
  add_output_flags(*cmd, o.outputs);

  return [options](const std::vector<std::string>& args) {
    const MergeOptions& opt = *options;
    check_output_dir(opt.out);
    nlohmann::json first;
    Suite suite;
    std::set<int> seen;
    int count = 0;
    std::vector<StudyRow> rows;
    for (const auto& dir : opt.shards) {
      const std::filesystem::path file = std::filesystem::path(dir) / "run.json";
      const nlohmann::json record = read_record(file);
      if (record.value("command", "") != "study" || !record.contains("shard") ||
          !record.contains("suite")) {
        throw io::InputError(file.string() + ": not the run.json of a study's shard");
      }
      if (first.is_null()) {
        first = record;
        suite = suite_names(record["suite"], file.string());
      } else if (record["suite"] != first["suite"]) {
        throw io::InputError(file.string() + ": the shard ran another suite or other seeds than " +
                             opt.shards.front());
      }
      const int k = record["shard"].value("index", -1), n = record["shard"].value("count", 0);
      if (count == 0) count = n;
      if (n != count || k < 0 || k >= n || !seen.insert(k).second) {
        throw io::InputError(file.string() + ": shard " + std::to_string(k) + "/" +
                             std::to_string(n) + " does not fit the others");
      }
      for (auto& r : read_study_csv(std::filesystem::path(dir) / "study.csv")) {
        rows.push_back(std::move(r));
      }
    }
    if (static_cast<int>(seen.size()) != count) {
      std::string missing;
      for (int k = 0; k < count; ++k) {
        if (!seen.count(k)) missing += (missing.empty() ? "" : ", ") + std::to_string(k);
      }
      throw io::InputError("merge: " + std::to_string(seen.size()) + " of " +
                           std::to_string(count) + " shards given; missing: " + missing);
    }
    rows = ordered_rows(suite, std::move(rows));

    nlohmann::json record = run_record("merge", args, sim::Scenario{});
    record["scenario"] = first["scenario"];
    record["suite"] = first["suite"];
    record["suite_file"] = first.value("suite_file", "");
    record["shards"] = opt.shards;
    const std::filesystem::path scenarios = std::filesystem::path(opt.shards.front()) / "scenarios";
    write_study(opt.out, suite, rows, record, false, opt.outputs,
                [&scenarios](const std::filesystem::path& dir) {
                  // Every shard wrote the same scenario files.
                  for (const auto& e : std::filesystem::directory_iterator(scenarios)) {
                    std::filesystem::copy_file(e.path(), dir / e.path().filename(),
                                               std::filesystem::copy_options::overwrite_existing);
                  }
                });
  };
}

}  // namespace anpc::cli
