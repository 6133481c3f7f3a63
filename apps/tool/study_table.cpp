// study.csv: a row per run, written and read back (for merging shards).
#include "tool/study.hpp"

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "anpc/sim/metric_table.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/metrics_table.hpp"
#include "io/table.hpp"
#include "tool/metrics_json.hpp"

namespace anpc::tool {

namespace {

const std::vector<std::string>& study_text_columns() {
  static const std::vector<std::string> c{"scenario", "controller", "seed", "status"};
  return c;
}

}  // namespace

double StudyRow::position_rms_after_m() const {
  return sim::metric("position_rms_after_m").get(metrics);
}

const std::vector<std::string>& study_columns() {
  static const std::vector<std::string> c = [] {
    std::vector<std::string> columns = study_text_columns();
    for (const auto& name : io::metric_names()) columns.push_back(name);
    return columns;
  }();
  return c;
}

std::vector<std::string> study_text(const StudyRow& r) {
  return {r.scenario, r.controller, std::to_string(r.seed), r.lost() ? "lost" : "ok"};
}

std::vector<double> study_values(const StudyRow& r) { return io::metric_values(r.metrics); }

std::string study_csv(const std::vector<StudyRow>& rows) {
  io::CsvText csv(study_columns());
  for (const auto& r : rows) csv.row(study_text(r), study_values(r));
  return csv.str();
}

StudyRow study_row_from(const std::vector<std::string>& text, const std::vector<double>& values,
                        const std::string& file, std::size_t line) {
  const auto at = [&](const std::string& column, const std::string& expected) {
    return io::input_error(file, column, "line " + std::to_string(line) + ": expected " + expected);
  };
  if (text.size() != study_text_columns().size()) {
    throw at("scenario", std::to_string(study_text_columns().size()) + " text fields");
  }
  if (values.size() != io::metric_names().size()) {
    throw at(io::metric_names().front(), std::to_string(io::metric_names().size()) + " metrics");
  }
  StudyRow r;
  r.scenario = text[0];
  r.controller = text[1];
  const std::string& seed = text[2];
  // Decimal digits only, and few enough for any of them to fit.
  if (seed.empty() || seed.size() > std::numeric_limits<std::uint64_t>::digits10 ||
      seed.find_first_not_of("0123456789") != std::string::npos) {
    throw at("seed", "a seed");
  }
  r.seed = std::stoull(seed);
  r.metrics = io::metrics_from_values([&](std::size_t i) { return values[i]; }, file, line);
  if (text[3] != "ok" && text[3] != "lost") throw at("status", "ok or lost");
  if ((text[3] == "lost") != r.lost()) {
    throw at("status", std::string(r.lost() ? "lost" : "ok") + " (tracking_lost_at_s)");
  }
  return r;
}

std::vector<StudyRow> read_study_csv(const std::filesystem::path& path) {
  const io::Table t = io::Table::read(path);
  std::vector<std::vector<std::string>> text;
  for (const auto& name : study_text_columns()) text.push_back(t.text(name));
  std::vector<std::vector<double>> numbers;
  for (const auto& name : io::metric_names()) {
    numbers.push_back(sim::metric(name).set != nullptr ? t.numbers(name)
                                                       : std::vector<double>(t.rows(), 0.0));
  }
  std::vector<StudyRow> rows;
  rows.reserve(t.rows());
  for (std::size_t i = 0; i < t.rows(); ++i) {
    std::vector<std::string> row_text;
    for (const auto& column : text) row_text.push_back(column[i]);
    std::vector<double> row_values;
    for (const auto& column : numbers) row_values.push_back(column[i]);
    rows.push_back(study_row_from(row_text, row_values, path.string(), i + 2));
  }
  return rows;
}

}  // namespace anpc::tool
