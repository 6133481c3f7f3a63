#pragma once
// The `anpc` command line: each command's flags, over the tool's runs and writers (tool/). A
// command's add_ function registers its subcommand on `app`; the function it returns runs it with
// the parsed flags and the command line (for the run record).

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace anpc::cli {

/// What a registered command runs, given the arguments of the command line.
using Command = std::function<void(const std::vector<std::string>&)>;

/// `anpc simulate`: the plant open loop under a PRBS or a torque file.
Command add_simulate(CLI::App& app);
/// `anpc identify`: learns the posture identifier from excitation data; writes model.json,
/// identification.csv and metrics.json.
Command add_identify(CLI::App& app);
/// `anpc track`: closed-loop tracking with a chosen controller; writes trajectory.csv,
/// metrics.json, run.json, the figures and report.html.
Command add_track(CLI::App& app);
/// `anpc compare`: every controller on each scenario; writes compare.csv and compare.md.
Command add_compare(CLI::App& app);
/// `anpc sweep`: the predictive controller over a grid of Q, R, N and seeds.
Command add_sweep(CLI::App& app);
/// `anpc study`: a suite's scenarios x controllers x seeds, or one shard of it.
Command add_study(CLI::App& app);
/// `anpc merge --out DIR SHARD_DIR...`: the shards of a study into the files one run writes.
Command add_merge(CLI::App& app);
/// `anpc reproduce`: the paper's experiments in one command.
Command add_reproduce(CLI::App& app);
/// `anpc plot RUN_DIR`: redraws the figures of a run's folder.
Command add_plot(CLI::App& app);

/// Runs the `anpc` command line; returns the process exit code (0 ok, 2 bad input, 3 a run lost
/// the robot, 1 failure).
int run(int argc, char** argv);

}  // namespace anpc::cli
