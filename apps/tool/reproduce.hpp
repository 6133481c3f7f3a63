#pragma once
// `anpc reproduce --out DIR`: the paper's study of section IV in one command: identification,
// feedforward training, the lemniscate and the square at N = 1 and N = 5 with the disturbance,
// the Q/R sweep; every figure, DIR/results.json and DIR/report.html.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "anpc/ident/metrics.hpp"
#include "anpc/recipe/run.hpp"
#include "plot/gnuplot.hpp"
#include "tool/batch.hpp"
#include "tool/sweep.hpp"

namespace anpc::tool {

/// The sweep's default grid (`anpc reproduce --q --r`).
struct ReproduceGrid {
  std::vector<double> q{1, 10, 100, 1000};  ///< [1/m^2]
  std::vector<double> r{0.01, 0.1, 1, 10};  ///< [1/(N m)^2]
};

/// What the stages of a reproduction tell as they go (each may be empty).
struct ReproduceStages {
  std::function<void(const std::string& stage)> begin;
  std::function<void(int done, int total, const std::string& detail)> progress;
  std::function<void(const std::string& detail)> end;
};

/// What `anpc reproduce` computes before it draws and writes (`anpc.reproduce` in Python).
struct Reproduction {
  std::map<std::string, sim::Scenario> scenarios;  ///< "lemniscate", "square", with the seed
  recipe::IdentificationSets sets;                 ///< the lemniscate robot's
  ident::IdentifierModel model;
  ident::IdentificationMetrics id_metrics;
  TrainedModels models;  ///< the identifier and the feedforward every run shares
  SweepGrid grid;        ///< Q x R at N = 5 on the lemniscate
  /// The jobs and their results: the reproduce_cases() paper cases first (lemniscate N = 1, 5,
  /// square N = 1, 5), then the sweep's runs (sweep_rows).
  std::vector<Job> jobs;
  std::vector<TrackResult> results;
  std::vector<SweepRow> sweep_rows;
};

/// The paper's cases and the Q/R sweep (`seed` overrides the scenarios'), on the MJCF robot file
/// `robot` in MuJoCo when given; throws io::InputError.
[[nodiscard]] Reproduction run_reproduce(const std::optional<std::uint64_t>& seed,
                                         const std::vector<double>& q, const std::vector<double>& r,
                                         const ReproduceStages& stages = {},
                                         const std::optional<std::string>& robot = std::nullopt);
/// How many of Reproduction::jobs are the paper's cases.
[[nodiscard]] std::size_t reproduce_cases();

/// One of the paper's tracking cases (section IV): a scenario at a horizon.
struct ReproduceCase {
  std::string scenario;  ///< "lemniscate" or "square"
  int horizon;           ///< N
  /// "lemniscate-n5": the case's name in results.json and the report.
  [[nodiscard]] std::string id() const { return scenario + "-n" + std::to_string(horizon); }
};
/// The paper's cases in the order reproduce runs them: each scenario at N = 1 and N = 5.
[[nodiscard]] const std::vector<ReproduceCase>& reproduce_case_list();
/// The figures of one scenario with its runs at each of `horizons` overlaid (the desired curves
/// once), named and titled after the paper's figures.
[[nodiscard]] std::vector<plot::Figure> overlaid_track_figures(
    const std::string& scenario, const std::vector<int>& horizons,
    const std::vector<const sim::RunResult*>& runs);
/// runs/CASE/metrics.json of case i.
[[nodiscard]] nlohmann::json reproduce_case_metrics(const Reproduction& rep, std::size_t i);
/// results.json's "identification".
[[nodiscard]] nlohmann::json reproduce_identification_json(const Reproduction& rep);

}  // namespace anpc::tool
