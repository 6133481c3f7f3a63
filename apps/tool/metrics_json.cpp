#include "tool/metrics_json.hpp"

#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/table.hpp"

namespace anpc::tool {

nlohmann::json pose_json(const Pose& p) { return {{"x", p.x()}, {"y", p.y()}, {"theta", p.z()}}; }

nlohmann::json loss_to_json(const std::optional<sim::TrackingLoss>& loss) {
  if (!loss) return nullptr;
  return {{"t_s", loss->t_s},
          {"reason", std::string(sim::to_string(loss->reason))},
          {"position_error_m", loss->position_error_m},
          {"bound_m", loss->bound_m}};
}

std::optional<sim::TrackingLoss> loss_from_json(const nlohmann::json& j, const std::string& file) {
  if (j.is_null()) return std::nullopt;
  sim::TrackingLoss loss;
  loss.t_s = j.value("t_s", 0.0);
  loss.position_error_m = j.value("position_error_m", 0.0);
  loss.bound_m = j.value("bound_m", 0.0);
  const std::string reason = j.value("reason", std::string());
  for (auto r :
       {sim::LossReason::PositionError, sim::LossReason::NonFiniteEstimate,
        sim::LossReason::NonFiniteState, sim::LossReason::Flipped, sim::LossReason::LeftFloor}) {
    if (reason == sim::to_string(r)) {
      loss.reason = r;
      return loss;
    }
  }
  throw io::input_error(file, "lost.reason", "unknown reason '" + reason + "'");
}

const std::vector<std::string>& trajectory_columns() {
  static const std::vector<std::string> columns({"t",
                                                 "x_r",
                                                 "y_r",
                                                 "theta_r",
                                                 "x",
                                                 "y",
                                                 "theta",
                                                 "v",
                                                 "omega",
                                                 "v_r",
                                                 "omega_r",
                                                 "tau_r",
                                                 "tau_l",
                                                 "tau_ref_r",
                                                 "tau_ref_l",
                                                 "tau_fb_r",
                                                 "tau_fb_l",
                                                 "e_x",
                                                 "e_y",
                                                 "e_theta",
                                                 "x_measured",
                                                 "y_measured",
                                                 "theta_measured",
                                                 "x_estimated",
                                                 "y_estimated",
                                                 "theta_estimated",
                                                 "max_position_error_between",
                                                 "iterations",
                                                 "status",
                                                 "motion_limited",
                                                 "slip_speed",
                                                 "compute_us"});
  return columns;
}

std::vector<double> trajectory_row(const sim::SampleRecord& r) {
  return {r.t_s,
          r.reference.x(),
          r.reference.y(),
          r.reference.z(),
          r.state.x_m,
          r.state.y_m,
          r.state.theta_rad,
          r.state.v_mps,
          r.state.omega_radps,
          r.reference_velocity.x(),
          r.reference_velocity.y(),
          r.tau.x(),
          r.tau.y(),
          r.tau_ref.x(),
          r.tau_ref.y(),
          r.tau_feedback.x(),
          r.tau_feedback.y(),
          r.error.x(),
          r.error.y(),
          r.error.z(),
          r.measured.x(),
          r.measured.y(),
          r.measured.z(),
          r.estimated.x(),
          r.estimated.y(),
          r.estimated.z(),
          r.max_position_error_between_m,
          static_cast<double>(r.iterations),
          static_cast<double>(static_cast<int>(r.status)),
          r.motion_limited ? 1.0 : 0.0,
          r.slip_speed_mps,
          r.compute_us};
}

io::CsvText trajectory_csv(const std::vector<sim::SampleRecord>& samples) {
  io::CsvText csv(trajectory_columns());
  for (const auto& r : samples) csv.row(trajectory_row(r));
  return csv;
}

std::vector<sim::SampleRecord> read_trajectory_csv(const std::filesystem::path& path) {
  const io::Table t = io::Table::read(path);
  // Columns an older trajectory.csv lacks: their defaults are below.
  const std::set<std::string> optional{"v_r",         "omega_r",     "motion_limited",
                                       "x_estimated", "y_estimated", "theta_estimated",
                                       "slip_speed"};
  // Every column trajectory_csv writes (its header, from a table without rows).
  std::map<std::string, std::vector<double>> c;
  std::istringstream header(trajectory_csv({}).str());
  for (std::string name; std::getline(header, name, ',');) {
    if (!name.empty() && name.back() == '\n') name.pop_back();
    if (optional.count(name) > 0 && !t.has(name)) continue;
    c[name] = t.numbers(name);
  }
  const bool has_reference_velocity = c.count("v_r") > 0 && c.count("omega_r") > 0;
  const bool has_estimated =
      c.count("x_estimated") > 0 && c.count("y_estimated") > 0 && c.count("theta_estimated") > 0;
  const bool has_motion_limited = c.count("motion_limited") > 0;
  std::vector<sim::SampleRecord> samples(t.rows());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    sim::SampleRecord& r = samples[i];
    r.t_s = c["t"][i];
    r.reference = Pose(c["x_r"][i], c["y_r"][i], c["theta_r"][i]);
    if (has_reference_velocity) r.reference_velocity = {c["v_r"][i], c["omega_r"][i]};
    r.state.x_m = c["x"][i];
    r.state.y_m = c["y"][i];
    r.state.theta_rad = c["theta"][i];
    r.state.v_mps = c["v"][i];
    r.state.omega_radps = c["omega"][i];
    r.measured = Pose(c["x_measured"][i], c["y_measured"][i], c["theta_measured"][i]);
    r.estimated = has_estimated
                      ? Pose(c["x_estimated"][i], c["y_estimated"][i], c["theta_estimated"][i])
                      : r.measured;
    r.tau = Torques(c["tau_r"][i], c["tau_l"][i]);
    r.tau_ref = Torques(c["tau_ref_r"][i], c["tau_ref_l"][i]);
    r.tau_feedback = Torques(c["tau_fb_r"][i], c["tau_fb_l"][i]);
    r.error = Pose(c["e_x"][i], c["e_y"][i], c["e_theta"][i]);
    r.iterations = static_cast<int>(c["iterations"][i]);
    const int status = static_cast<int>(c["status"][i]);
    if (status < 0 || status > static_cast<int>(Status::InvalidInput)) {
      throw io::input_error(
          path.string(), "",
          "line " + std::to_string(i + 2) + ": unknown status " + std::to_string(status));
    }
    r.status = static_cast<Status>(status);
    if (has_motion_limited) {
      const double limited = c["motion_limited"][i];
      if (limited != 0 && limited != 1) {
        throw io::input_error(path.string(), "",
                              "line " + std::to_string(i + 2) +
                                  ", column 'motion_limited': expected 0 or 1, got " +
                                  std::to_string(limited));
      }
      r.motion_limited = limited == 1;
    }
    r.compute_us = c["compute_us"][i];
    if (c.count("slip_speed") > 0) r.slip_speed_mps = c["slip_speed"][i];
    r.max_position_error_between_m = c["max_position_error_between"][i];
  }
  return samples;
}

}  // namespace anpc::tool
