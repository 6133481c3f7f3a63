#include "io/metrics_table.hpp"

#include <cmath>
#include <cstdint>

#include "anpc/sim/metric_table.hpp"
#include "io/error.hpp"
#include "io/number_text.hpp"

namespace anpc::io {

nlohmann::json metrics_to_json(const sim::Metrics& m, double transient_s) {
  nlohmann::json j = nlohmann::json::object();
  for (const sim::MetricColumn& c : sim::metric_columns()) {
    const double v = c.get(m);
    nlohmann::json& at = j[nlohmann::json::json_pointer(std::string(c.json_pointer))];
    if (c.kind == sim::MetricKind::Count) {
      at = static_cast<std::int64_t>(v);
    } else if (c.kind == sim::MetricKind::LossReason) {
      at = m.lost ? nlohmann::json(std::string(sim::to_string(m.lost->reason))) : nullptr;
    } else if (std::isfinite(v)) {
      at = v;
    } else {
      at = nullptr;
    }
  }
  j["transient_s"] = transient_s;
  j["tracking_lost"] = m.lost ? nlohmann::json(sim::describe(*m.lost)) : nlohmann::json(nullptr);
  return j;
}

const std::vector<std::string>& metric_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const sim::MetricColumn& c : sim::metric_columns()) n.emplace_back(c.name);
    return n;
  }();
  return names;
}

std::vector<double> metric_values(const sim::Metrics& m) {
  std::vector<double> v;
  v.reserve(sim::metric_columns().size());
  for (const sim::MetricColumn& c : sim::metric_columns()) v.push_back(c.get(m));
  return v;
}

sim::Metrics metrics_from_values(const std::function<double(std::size_t)>& value,
                                 const std::string& file, std::size_t line) {
  sim::Metrics m;
  const auto columns = sim::metric_columns();
  bool has_time = false, has_reason = false;  // of a loss
  for (std::size_t i = 0; i < columns.size(); ++i) {
    const sim::MetricColumn& c = columns[i];
    if (c.set == nullptr) continue;
    const double v = value(i);
    if (!c.accepts(v)) {
      const char* expected = c.kind == sim::MetricKind::Count        ? "a count"
                             : c.kind == sim::MetricKind::LossReason ? "a loss reason's code"
                                                                     : "a finite number or nan";
      throw input_error(
          file, std::string(c.name),
          "line " + std::to_string(line) + ": expected " + expected + ", got " + number_text(v));
    }
    c.set(m, v);
    if (c.name == "tracking_lost_at_s") has_time = !std::isnan(v);
    if (c.kind == sim::MetricKind::LossReason) has_reason = !std::isnan(v);
  }
  if (has_time != has_reason) {
    throw input_error(file, "tracking_lost_reason",
                      "line " + std::to_string(line) +
                          ": a lost run has a time and a reason, a run not lost neither");
  }
  return m;
}

std::vector<sim::Metrics> read_metrics(const Table& table, const std::string& file) {
  std::vector<std::vector<double>> columns;  // the derived ones are not read
  for (const sim::MetricColumn& c : sim::metric_columns()) {
    columns.push_back(c.set != nullptr ? table.numbers(std::string(c.name))
                                       : std::vector<double>(table.rows(), 0.0));
  }
  std::vector<sim::Metrics> out;
  out.reserve(table.rows());
  for (std::size_t row = 0; row < table.rows(); ++row) {
    out.push_back(
        metrics_from_values([&](std::size_t i) { return columns[i][row]; }, file, row + 2));
  }
  return out;
}

}  // namespace anpc::io
