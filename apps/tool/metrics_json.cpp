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

nlohmann::json metrics_to_json(const sim::Metrics& m, double transient_s) {
  nlohmann::json statuses;
  for (auto s : {Status::Ok, Status::MaxIterations, Status::TimeBudget, Status::NonFinite,
                 Status::InvalidInput}) {
    statuses[std::string(to_string(s))] = m.status_counts[static_cast<std::size_t>(s)];
  }
  return {
      {"samples", m.samples},
      {"transient_s", transient_s},
      {"mse", pose_json(m.mse)},
      {"max_abs_error_after_transient", pose_json(m.max_abs_error_after_transient)},
      {"rms_after_transient", pose_json(m.rms_after_transient)},
      {"max_abs_torque", {{"right", m.max_abs_torque.x()}, {"left", m.max_abs_torque.y()}}},
      {"control_effort", m.control_effort},
      {"torque_total_variation", m.torque_total_variation},
      {"max_position_error_at_samples_after_transient",
       m.max_position_error_at_samples_after_transient_m},
      {"max_position_error_between_samples", m.max_position_error_between_samples_m},
      {"velocity_reversals_whole_run", m.velocity_reversals_whole_run},
      {"velocity_reversals_after_transient", m.velocity_reversals_after_transient},
      {"peak_speed_mps", m.peak_speed_mps},
      {"peak_angular_speed_radps", m.peak_angular_speed_radps},
      {"reference_peak_speed_mps", m.reference_peak_speed_mps},
      {"motion_limited_samples", m.motion_limited_samples},
      {"wheel_slip_samples", m.wheel_slip_samples},
      {"peak_slip_speed_mps", m.peak_slip_speed_mps},
      {"max_iterations_fraction", m.max_iterations_fraction()},
      {"tracking_lost_at_s", m.lost ? nlohmann::json(m.lost->t_s) : nlohmann::json(nullptr)},
      {"tracking_lost_reason", m.lost ? nlohmann::json(std::string(sim::to_string(m.lost->reason)))
                                      : nlohmann::json(nullptr)},
      {"tracking_lost", m.lost ? nlohmann::json(sim::describe(*m.lost)) : nlohmann::json(nullptr)},
      {"compute_time_us",
       {{"median", m.compute_us_median}, {"p99", m.compute_us_p99}, {"max", m.compute_us_max}}},
      {"status_counts", statuses}};
}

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

const std::vector<std::string>& error_columns() {
  static const std::vector<std::string> c = [] {
    std::vector<std::string> names;
    for (const char* quantity : {"mse", "rms_after", "max_after"}) {
      for (auto& name : io::pose_columns(quantity)) names.push_back(std::move(name));
    }
    names.emplace_back("max_between_samples_m");
    return names;
  }();
  return c;
}

std::vector<double> error_values(const sim::Metrics& m) {
  std::vector<double> v;
  for (const Pose& p : {m.mse, m.rms_after_transient, m.max_abs_error_after_transient}) {
    v.insert(v.end(), {p.x(), p.y(), p.z()});
  }
  v.push_back(m.max_position_error_between_samples_m);
  return v;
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
