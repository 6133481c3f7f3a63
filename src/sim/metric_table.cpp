#include "anpc/sim/metric_table.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace anpc::sim {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The accessors of a member of Metrics (a number, a count, a pose's or the torques' component).
template <auto Field>
double get_field(const Metrics& m) {
  return static_cast<double>(m.*Field);
}
template <auto Field>
void set_field(Metrics& m, double v) {
  using T = std::remove_reference_t<decltype(m.*Field)>;
  m.*Field = static_cast<T>(v);
}
template <auto Field, int I>
double get_component(const Metrics& m) {
  return (m.*Field)(I);
}
template <auto Field, int I>
void set_component(Metrics& m, double v) {
  (m.*Field)(I) = v;
}
template <Status S>
double get_status(const Metrics& m) {
  return m.status_counts[static_cast<std::size_t>(S)];
}
template <Status S>
void set_status(Metrics& m, double v) {
  m.status_counts[static_cast<std::size_t>(S)] = static_cast<int>(v);
}

template <auto Field>
constexpr MetricColumn real(std::string_view name, std::string_view json_pointer,
                            std::string_view unit, std::string_view what) {
  return {name, json_pointer, unit, what, MetricKind::Real, &get_field<Field>, &set_field<Field>};
}
template <auto Field>
constexpr MetricColumn count(std::string_view name, std::string_view json_pointer,
                             std::string_view what) {
  return {name, json_pointer, "1", what, MetricKind::Count, &get_field<Field>, &set_field<Field>};
}
template <auto Field, int I>
constexpr MetricColumn component(std::string_view name, std::string_view json_pointer,
                                 std::string_view unit, std::string_view what) {
  return {name,
          json_pointer,
          unit,
          what,
          MetricKind::Real,
          &get_component<Field, I>,
          &set_component<Field, I>};
}
template <Status S>
constexpr MetricColumn status(std::string_view name, std::string_view json_pointer,
                              std::string_view what) {
  return {name, json_pointer, "1", what, MetricKind::Count, &get_status<S>, &set_status<S>};
}

constexpr MetricColumn wall_clock(MetricColumn c) {
  c.wall_clock = true;
  return c;
}

TrackingLoss& loss_of(Metrics& m) {
  if (!m.lost) m.lost = TrackingLoss{0.0, LossReason::PositionError, kNaN, kNaN};
  return *m.lost;
}

const std::array kColumns{
    count<&Metrics::samples>("samples", "/samples", "samples recorded (fewer when lost)"),
    component<&Metrics::mse, 0>("mse_x", "/mse/x", "m^2", "MSE of e_x, all samples"),
    component<&Metrics::mse, 1>("mse_y", "/mse/y", "m^2", "MSE of e_y, all samples"),
    component<&Metrics::mse, 2>("mse_theta", "/mse/theta", "rad^2", "MSE of e_theta, all samples"),
    component<&Metrics::rms_after_transient, 0>("rms_after_x", "/rms_after_transient/x", "m",
                                                "RMS of e_x after the transient"),
    component<&Metrics::rms_after_transient, 1>("rms_after_y", "/rms_after_transient/y", "m",
                                                "RMS of e_y after the transient"),
    component<&Metrics::rms_after_transient, 2>("rms_after_theta", "/rms_after_transient/theta",
                                                "rad", "RMS of e_theta after the transient"),
    MetricColumn{"position_rms_after_m", "/position_rms_after_transient", "m",
                 "RMS of the position error (e_x, e_y) after the transient; +inf for a lost "
                 "run, so that it ranks last",
                 MetricKind::Real,
                 [](const Metrics& m) {
                   return m.lost ? std::numeric_limits<double>::infinity()
                                 : std::hypot(m.rms_after_transient.x(), m.rms_after_transient.y());
                 },
                 nullptr},
    component<&Metrics::max_abs_error_after_transient, 0>(
        "max_after_x", "/max_abs_error_after_transient/x", "m",
        "largest absolute e_x after the transient"),
    component<&Metrics::max_abs_error_after_transient, 1>(
        "max_after_y", "/max_abs_error_after_transient/y", "m",
        "largest absolute e_y after the transient"),
    component<&Metrics::max_abs_error_after_transient, 2>(
        "max_after_theta", "/max_abs_error_after_transient/theta", "rad",
        "largest absolute e_theta after the transient"),
    real<&Metrics::max_position_error_at_samples_after_transient_m>(
        "max_after_position_m", "/max_position_error_at_samples_after_transient", "m",
        "largest position error at the samples after the transient"),
    real<&Metrics::max_position_error_between_samples_m>(
        "max_between_samples_m", "/max_position_error_between_samples", "m",
        "largest position error on the plant's steps between the samples, after the "
        "transient"),
    component<&Metrics::max_abs_torque, 0>("max_abs_torque_right", "/max_abs_torque/right", "N m",
                                           "largest absolute tau_R applied"),
    component<&Metrics::max_abs_torque, 1>("max_abs_torque_left", "/max_abs_torque/left", "N m",
                                           "largest absolute tau_L applied"),
    real<&Metrics::control_effort>("control_effort", "/control_effort", "N^2 m^2",
                                   "sum over the samples of tau_R^2 + tau_L^2"),
    real<&Metrics::torque_total_variation>(
        "torque_total_variation", "/torque_total_variation", "N m",
        "the sum of the torques' absolute changes from sample to sample, both wheels"),
    count<&Metrics::velocity_reversals_whole_run>(
        "velocity_reversals_whole_run", "/velocity_reversals_whole_run",
        "direction changes of v (from beyond 1 mm/s one way to beyond it the other), "
        "whole run"),
    count<&Metrics::velocity_reversals_after_transient>(
        "velocity_reversals_after_transient", "/velocity_reversals_after_transient",
        "direction changes of v after the transient"),
    real<&Metrics::peak_speed_mps>("peak_speed_mps", "/peak_speed_mps", "m/s",
                                   "largest absolute v at the samples"),
    real<&Metrics::peak_angular_speed_radps>("peak_angular_speed_radps",
                                             "/peak_angular_speed_radps", "rad/s",
                                             "largest absolute omega at the samples"),
    real<&Metrics::reference_peak_speed_mps>("reference_peak_speed_mps",
                                             "/reference_peak_speed_mps", "m/s",
                                             "the reference's fastest sample (chord / Ts)"),
    count<&Metrics::motion_limited_samples>("motion_limited_samples", "/motion_limited_samples",
                                            "samples whose torques the speed limits changed"),
    count<&Metrics::wheel_slip_samples>("wheel_slip_samples", "/wheel_slip_samples",
                                        "samples in which a wheel slipped"),
    real<&Metrics::peak_slip_speed_mps>("peak_slip_speed_mps", "/peak_slip_speed_mps", "m/s",
                                        "the largest wheel slip speed"),
    status<Status::Ok>("status_ok", "/status_counts/ok", "steps that converged"),
    status<Status::MaxIterations>("status_max_iterations", "/status_counts/max_iterations",
                                  "steps that stopped on the optimiser's iteration limit"),
    status<Status::TimeBudget>("status_time_budget", "/status_counts/time_budget",
                               "steps that stopped on the time budget"),
    status<Status::NonFinite>("status_non_finite", "/status_counts/non_finite",
                              "steps that met a non-finite value"),
    status<Status::InvalidInput>("status_invalid_input", "/status_counts/invalid_input",
                                 "steps given invalid input"),
    MetricColumn{"max_iterations_fraction", "/max_iterations_fraction", "1",
                 "the fraction of the steps that stopped on the iteration limit", MetricKind::Real,
                 [](const Metrics& m) { return m.max_iterations_fraction(); }, nullptr},
    MetricColumn{"tracking_lost_at_s", "/tracking_lost_at_s", "s",
                 "when the run lost the robot; none when it tracked to its end",
                 MetricKind::Optional, [](const Metrics& m) { return m.lost ? m.lost->t_s : kNaN; },
                 [](Metrics& m, double v) {
                   if (std::isnan(v)) {
                     m.lost.reset();
                   } else {
                     loss_of(m).t_s = v;
                   }
                 }},
    MetricColumn{"tracking_lost_reason", "/tracking_lost_reason", "",
                 "why the run lost the robot (position_error, non_finite_estimate, "
                 "non_finite_state, flipped, left_floor)",
                 MetricKind::LossReason,
                 [](const Metrics& m) {
                   return m.lost ? static_cast<double>(static_cast<int>(m.lost->reason)) : kNaN;
                 },
                 [](Metrics& m, double v) {
                   if (!std::isnan(v))
                     loss_of(m).reason = static_cast<LossReason>(static_cast<int>(v));
                 }},
    wall_clock(real<&Metrics::compute_us_median>("step_us_median", "/compute_time_us/median", "us",
                                                 "the controller's step, wall clock, median")),
    wall_clock(
        real<&Metrics::compute_us_p99>("step_us_p99", "/compute_time_us/p99", "us",
                                       "the controller's step, wall clock, 99th percentile")),
    wall_clock(real<&Metrics::compute_us_max>("step_us_max", "/compute_time_us/max", "us",
                                              "the controller's step, wall clock, largest")),
};

}  // namespace

bool MetricColumn::accepts(double value) const {
  switch (kind) {
    case MetricKind::Real:
      return true;
    case MetricKind::Optional:
      return std::isnan(value) || std::isfinite(value);
    case MetricKind::Count:
      return value >= 0 && value <= kMaxCount && value == std::floor(value);
    case MetricKind::LossReason:
      return std::isnan(value) ||
             (value >= 0 && value <= static_cast<double>(LossReason::LeftFloor) &&
              value == std::floor(value));
  }
  return false;
}

std::span<const MetricColumn> metric_columns() { return kColumns; }

const MetricColumn* find_metric(std::string_view name) {
  for (const auto& c : kColumns) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

std::vector<const MetricColumn*> metrics_named(std::initializer_list<std::string_view> names) {
  std::vector<const MetricColumn*> out;
  for (const std::string_view name : names) out.push_back(&metric(name));
  return out;
}

std::string_view to_string(MetricKind kind) {
  switch (kind) {
    case MetricKind::Real:
      return "real";
    case MetricKind::Count:
      return "count";
    case MetricKind::Optional:
      return "optional";
    case MetricKind::LossReason:
      return "loss_reason";
  }
  return "unknown";
}

const MetricColumn& metric(std::string_view name) {
  const MetricColumn* c = find_metric(name);
  if (c == nullptr) throw std::out_of_range("no metric named " + std::string(name));
  return *c;
}

}  // namespace anpc::sim
