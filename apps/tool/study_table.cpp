// study.csv: a row per run, written and read back (for merging shards).
#include "tool/study.hpp"

#include <cmath>
#include <map>
#include <utility>

#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/table.hpp"
#include "tool/common.hpp"

namespace anpc::tool {

namespace {

const std::vector<std::string>& study_text_columns() {
  static const std::vector<std::string> c{"scenario", "controller", "seed", "status"};
  return c;
}

const std::vector<std::string>& study_number_columns() {
  static const std::vector<std::string> c = [] {
    std::vector<std::string> names{"tracking_lost_at_s"};
    for (const char* pose : {"mse", "rms_after"}) {
      for (auto& name : io::pose_columns(pose)) names.push_back(std::move(name));
    }
    for (const char* name :
         {"position_rms_after_m", "max_after_position_m", "velocity_reversals",
          "velocity_reversals_after_transient", "peak_speed_mps", "control_effort",
          "motion_limited_samples", "max_iteration_steps", "samples", "step_us_median"}) {
      names.emplace_back(name);
    }
    return names;
  }();
  return c;
}

}  // namespace

double StudyRow::position_rms_after_m() const {
  return lost ? kInf : std::hypot(rms_after.x(), rms_after.y());
}

const std::vector<std::string>& study_columns() {
  static const std::vector<std::string> c = [] {
    std::vector<std::string> columns = study_text_columns();
    for (const auto& name : study_number_columns()) columns.push_back(name);
    return columns;
  }();
  return c;
}

std::vector<std::string> study_text(const StudyRow& r) {
  return {r.scenario, r.controller, std::to_string(r.seed), r.lost ? "lost" : "ok"};
}

std::vector<double> study_values(const StudyRow& r) {
  return {r.tracking_lost_at_s,
          r.mse.x(),
          r.mse.y(),
          r.mse.z(),
          r.rms_after.x(),
          r.rms_after.y(),
          r.rms_after.z(),
          r.position_rms_after_m(),
          r.max_after_position_m,
          static_cast<double>(r.velocity_reversals),
          static_cast<double>(r.velocity_reversals_after_transient),
          r.peak_speed_mps,
          r.control_effort,
          static_cast<double>(r.motion_limited_samples),
          static_cast<double>(r.max_iteration_steps),
          static_cast<double>(r.samples),
          r.step_us_median};
}

std::string study_csv(const std::vector<StudyRow>& rows) {
  io::CsvText csv(study_columns());
  for (const auto& r : rows) csv.row(study_text(r), study_values(r));
  return csv.str();
}

std::vector<StudyRow> read_study_csv(const std::filesystem::path& path) {
  const io::Table t = io::Table::read(path);
  std::map<std::string, std::vector<double>> c;
  for (const auto& name : study_number_columns()) c[name] = t.numbers(name);
  const auto scenarios = t.text("scenario");
  const auto controllers = t.text("controller");
  const auto seeds = t.numbers("seed");
  const auto statuses = t.text("status");
  std::vector<StudyRow> rows(t.rows());
  auto as_int = [&](const std::string& column, std::size_t i) {
    const double v = c[column][i];
    if (!(v >= 0 && v <= 1e9) || v != std::floor(v)) {
      throw io::input_error(path.string(), column,
                            "line " + std::to_string(i + 2) + ": expected a count");
    }
    return static_cast<int>(v);
  };
  for (std::size_t i = 0; i < rows.size(); ++i) {
    StudyRow& r = rows[i];
    r.scenario = scenarios[i];
    r.controller = controllers[i];
    if (!(seeds[i] >= 0) || seeds[i] != std::floor(seeds[i])) {
      throw io::input_error(path.string(), "seed",
                            "line " + std::to_string(i + 2) + ": expected a seed");
    }
    r.seed = static_cast<std::uint64_t>(seeds[i]);
    if (statuses[i] != "ok" && statuses[i] != "lost") {
      throw io::input_error(path.string(), "status",
                            "line " + std::to_string(i + 2) + ": expected ok or lost");
    }
    r.lost = statuses[i] == "lost";
    r.tracking_lost_at_s = c["tracking_lost_at_s"][i];
    r.mse = Pose(c["mse_x"][i], c["mse_y"][i], c["mse_theta"][i]);
    r.rms_after = Pose(c["rms_after_x"][i], c["rms_after_y"][i], c["rms_after_theta"][i]);
    r.max_after_position_m = c["max_after_position_m"][i];
    r.velocity_reversals = as_int("velocity_reversals", i);
    r.velocity_reversals_after_transient = as_int("velocity_reversals_after_transient", i);
    r.peak_speed_mps = c["peak_speed_mps"][i];
    r.control_effort = c["control_effort"][i];
    r.motion_limited_samples = as_int("motion_limited_samples", i);
    r.max_iteration_steps = as_int("max_iteration_steps", i);
    r.samples = as_int("samples", i);
    r.step_us_median = c["step_us_median"][i];
  }
  return rows;
}

}  // namespace anpc::tool
