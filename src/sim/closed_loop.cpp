#include "anpc/sim/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>

#include "anpc/plant/kinematics.hpp"

namespace anpc::sim {

void ClosedLoopSettings::validate() const {
  if (!std::isfinite(sample_time_s) || sample_time_s <= 0.0) {
    throw std::invalid_argument("sample_time_s must be a finite positive number");
  }
  if (!std::isfinite(duration_s) || duration_s < 0.0) {
    throw std::invalid_argument("duration_s must be finite and >= 0");
  }
  if (!initial_pose.allFinite()) throw std::invalid_argument("initial_pose must be finite");
  if (!std::isfinite(transient_s) || transient_s < 0.0) {
    throw std::invalid_argument("transient_s must be finite and >= 0");
  }
  if (!(lost_position_error_m > 0.0)) {
    throw std::invalid_argument("lost_position_error_m must be positive (or infinite)");
  }
  if (!(slip_threshold_mps > 0.0) || !std::isfinite(slip_threshold_mps)) {
    throw std::invalid_argument("slip_threshold_mps must be finite and positive");
  }
  sensor.validate();
}

std::string_view to_string(LossReason reason) {
  switch (reason) {
    case LossReason::PositionError:
      return "position_error";
    case LossReason::NonFiniteEstimate:
      return "non_finite_estimate";
    case LossReason::NonFiniteState:
      return "non_finite_state";
    case LossReason::Flipped:
      return "flipped";
    case LossReason::LeftFloor:
      return "left_floor";
  }
  return "unknown";
}

namespace {
// "; in the 5 s before it, ..." with each cause of at least kLossCauseShare of the samples.
std::string loss_causes(const TrackingLoss& loss) {
  if (loss.window_samples <= 0) return "";
  const auto share = [&](int n) { return n / static_cast<double>(loss.window_samples); };
  std::string causes;
  const auto add = [&](int n, const char* what, const char* setting) {
    if (share(n) < kLossCauseShare) return;
    char part[256];
    std::snprintf(part, sizeof part, "%s%s on %.0f %% of the samples (%s)",
                  causes.empty() ? "" : ", ", what, 100.0 * share(n), setting);
    causes += part;
  };
  add(loss.torque_limited, "the torques were at their limits", "torque_limits");
  add(loss.speed_limited, "the speed limits changed the torques",
      "controller.max_speed_mps, max_angular_speed_radps");
  add(loss.iteration_limited, "the optimiser stopped at its iteration limit",
      "controller.max_iterations");
  add(loss.slipping, "a wheel slipped", "the torque range or the floor's friction");
  char window[64];
  std::snprintf(window, sizeof window, "; in the %.3g s before it, ", kLossWindow_s);
  if (causes.empty()) {
    return std::string(window) +
           "no torque, speed or iteration limit was active and no wheel "
           "slipped";
  }
  return window + causes;
}
}  // namespace

std::string describe(const TrackingLoss& loss) {
  const auto number = [](double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.4g", v);
    return std::string(buffer);
  };
  const std::string at = " at t = " + number(loss.t_s) + " s";
  switch (loss.reason) {
    case LossReason::PositionError:
      return "the position error " + number(loss.position_error_m) + " m passed the bound of " +
             number(loss.bound_m) + " m" + at + loss_causes(loss);
    case LossReason::NonFiniteEstimate:
      return "the controller's state estimate stopped being finite" + at;
    case LossReason::NonFiniteState:
      return "the robot's state stopped being finite" + at;
    case LossReason::Flipped:
      return "the robot tipped over (its chassis tilted past 60 degrees)" + at;
    case LossReason::LeftFloor:
      return "the robot left the floor (its chassis rose more than a wheel radius)" + at;
  }
  return "lost" + at;
}

RunResult run_closed_loop(const ClosedLoopSettings& settings,
                          const trajectory::Trajectory& reference,
                          control::Controller& controller) {
  settings.validate();
  const std::unique_ptr<plant::Plant> plant = plant::make_plant(settings.robot, settings.engine);
  return run_closed_loop(settings, reference, controller, *plant);
}

namespace {
// The causes of a loss the samples of the kLossWindow_s before it show (TrackingLoss).
void count_loss_causes(const std::vector<SampleRecord>& samples, const plant::TorqueLimits& limits,
                       double slip_threshold_mps, TrackingLoss& loss) {
  const auto at_limit = [](double tau, double limit) {
    return std::isfinite(limit) && std::abs(tau) >= limit * (1.0 - 1e-6);
  };
  for (auto it = samples.rbegin(); it != samples.rend(); ++it) {
    const SampleRecord& r = *it;
    if (r.t_s < loss.t_s - kLossWindow_s - 1e-9) break;
    ++loss.window_samples;
    if (at_limit(r.tau.x(), limits.max_abs_right_Nm) || at_limit(r.tau.y(), limits.max_abs_left_Nm))
      ++loss.torque_limited;
    if (r.motion_limited) ++loss.speed_limited;
    if (r.status == Status::MaxIterations) ++loss.iteration_limited;
    if (r.slip_speed_mps > slip_threshold_mps) ++loss.slipping;
  }
}
}  // namespace

RunResult run_closed_loop(const ClosedLoopSettings& settings,
                          const trajectory::Trajectory& reference, control::Controller& controller,
                          plant::Plant& robot) {
  settings.validate();
  plant::PoseSensor sensor(settings.sensor);
  const double ts = settings.sample_time_s;
  const auto steps = static_cast<int>(std::llround(settings.duration_s / ts));
  const int panels = std::max(1, robot.substeps_per_sample());

  robot.reset(
      {settings.initial_pose.x(), settings.initial_pose.y(), settings.initial_pose.z(), 0, 0});
  sensor.reset(robot.state());
  controller.reset(settings.initial_pose);

  std::vector<Pose> window(static_cast<std::size_t>(controller.horizon()) + 1);
  std::vector<Pose> substeps(static_cast<std::size_t>(panels));
  RunResult result;
  std::optional<TrackingLoss> lost;
  result.samples.reserve(static_cast<std::size_t>(steps) + 1);
  Torques last_applied = Torques::Zero();

  for (int k = 0; k <= steps; ++k) {
    const double t = k * ts;
    const PlantState& s = robot.state();
    SampleRecord rec;
    rec.t_s = t;
    rec.reference = reference.pose(t);
    rec.reference_velocity = 0.5 * (plant::arc_velocity(reference.pose(t - ts), rec.reference, ts) +
                                    plant::arc_velocity(rec.reference, reference.pose(t + ts), ts));
    rec.state = s;
    // The controller sees only what the sensor gives.
    const plant::Measurement measurement = sensor.measure(s, k == 0 ? 0.0 : ts);
    rec.measured = measurement.pose;
    rec.has_wheel_speeds = measurement.has_wheel_speeds;
    rec.wheel_speeds_radps = measurement.wheel_speeds_radps;
    rec.error = pose_error(rec.reference, s.pose());

    reference.sample_window(k, ts, window);
    control::ControlInput input;
    input.t_s = t;
    input.measured_pose = measurement.pose;
    input.has_wheel_speeds = measurement.has_wheel_speeds;
    input.wheel_speeds_radps = measurement.wheel_speeds_radps;
    input.reference = window;
    input.last_applied = last_applied;
    control::ControlOutput output;
    const auto start = std::chrono::steady_clock::now();
    rec.status = controller.step(input, output);
    const auto stop = std::chrono::steady_clock::now();
    rec.compute_us = std::chrono::duration<double, std::micro>(stop - start).count();
    rec.iterations = output.iterations;
    rec.estimated = output.estimated_pose;
    rec.tau_ref = output.tau_ref;
    rec.tau_feedback = output.tau_feedback;
    rec.motion_limited = output.motion_limited;

    // Lost: the run stops at this sample, which is recorded with the torques it would apply.
    const double position_error = rec.error.head<2>().norm();
    std::optional<LossReason> loss;
    if (!s.pose().allFinite() || !std::isfinite(s.v_mps) || !std::isfinite(s.omega_radps) ||
        robot.fault() == plant::PlantFault::NonFinite) {
      loss = LossReason::NonFiniteState;
    } else if (robot.fault() == plant::PlantFault::Flipped) {
      loss = LossReason::Flipped;
    } else if (robot.fault() == plant::PlantFault::LeftFloor) {
      loss = LossReason::LeftFloor;
    } else if (!output.estimated_pose.allFinite()) {
      loss = LossReason::NonFiniteEstimate;
    } else if (position_error > settings.lost_position_error_m) {
      loss = LossReason::PositionError;
    }
    if (loss) {
      lost = TrackingLoss{t, *loss, position_error, settings.lost_position_error_m};
      count_loss_causes(result.samples, robot.torque_limits(), settings.slip_threshold_mps, *lost);
    }

    if (k < steps && !loss) {
      rec.tau = robot.step(output.tau.allFinite() ? output.tau : Torques::Zero(), ts, substeps);
      double worst = 0.0;
      for (int j = 0; j < panels; ++j) {
        const Pose r = reference.pose(t + (j + 1) * ts / panels);
        worst = std::max(worst, std::hypot(r.x() - substeps[j].x(), r.y() - substeps[j].y()));
      }
      rec.max_position_error_between_m = worst;
      rec.slip_speed_mps = robot.last_peak_slip_mps();
      last_applied = rec.tau;
    } else {
      rec.tau = robot.torque_limits().clamp(output.tau.allFinite() ? output.tau : Torques::Zero());
    }
    result.samples.push_back(rec);
    if (loss) break;
  }
  result.metrics =
      compute_metrics(result.samples, settings.transient_s, settings.slip_threshold_mps);
  result.metrics.lost = lost;
  return result;
}

Metrics metrics_of_record(std::vector<SampleRecord>& samples, const ClosedLoopSettings& settings,
                          const plant::TorqueLimits& limits) {
  std::optional<TrackingLoss> lost;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    SampleRecord& r = samples[k];
    r.error = pose_error(r.reference, r.state.pose());
    const double position_error = r.error.head<2>().norm();
    if (!(position_error <= settings.lost_position_error_m)) {  // NaN too
      lost = TrackingLoss{
          r.t_s,
          r.state.pose().allFinite() ? LossReason::PositionError : LossReason::NonFiniteState,
          position_error, settings.lost_position_error_m};
      const SampleRecord at_loss = r;
      samples.resize(k);
      count_loss_causes(samples, limits, settings.slip_threshold_mps, *lost);
      samples.push_back(at_loss);
      break;
    }
  }
  Metrics m = compute_metrics(samples, settings.transient_s, settings.slip_threshold_mps);
  m.lost = lost;
  return m;
}

Metrics compute_metrics(const std::vector<SampleRecord>& samples, double transient_s,
                        double slip_threshold_mps) {
  Metrics m;
  m.samples = static_cast<int>(samples.size());
  if (samples.empty()) return m;
  int after = 0;
  double last_sign_whole = 0.0, last_sign_after = 0.0;
  // A reversal is a change of the direction of travel: v crossing from above +eps to below
  // -eps or back (eps = 1 mm/s, so that stopping at a corner is not counted).
  constexpr double kReversalThreshold_mps = 1e-3;
  const auto count_reversal = [&](double v, double& last_sign, int& count) {
    const double sign =
        v > kReversalThreshold_mps ? 1.0 : (v < -kReversalThreshold_mps ? -1.0 : 0.0);
    if (sign == 0.0) return;
    if (last_sign != 0.0 && sign != last_sign) ++count;
    last_sign = sign;
  };
  std::vector<double> times;
  times.reserve(samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const SampleRecord& r = samples[k];
    const Pose e2 = r.error.cwiseAbs2();
    m.mse += e2;
    m.max_abs_torque = m.max_abs_torque.cwiseMax(r.tau.cwiseAbs());
    m.control_effort += r.tau.squaredNorm();
    if (k > 0) m.torque_total_variation += (r.tau - samples[k - 1].tau).cwiseAbs().sum();
    m.status_counts[static_cast<std::size_t>(r.status)] += 1;
    times.push_back(r.compute_us);
    count_reversal(r.state.v_mps, last_sign_whole, m.velocity_reversals_whole_run);
    m.peak_speed_mps = std::max(m.peak_speed_mps, std::abs(r.state.v_mps));
    m.peak_angular_speed_radps =
        std::max(m.peak_angular_speed_radps, std::abs(r.state.omega_radps));
    if (r.motion_limited) ++m.motion_limited_samples;
    if (r.slip_speed_mps > slip_threshold_mps) ++m.wheel_slip_samples;
    m.peak_slip_speed_mps = std::max(m.peak_slip_speed_mps, r.slip_speed_mps);
    if (k > 0) {
      const Pose& a = samples[k - 1].reference;
      const Pose& b = r.reference;
      const double dt = r.t_s - samples[k - 1].t_s;
      if (dt > 0) {
        m.reference_peak_speed_mps =
            std::max(m.reference_peak_speed_mps, std::hypot(b.x() - a.x(), b.y() - a.y()) / dt);
      }
    }
    if (r.t_s + 1e-9 >= transient_s) {
      ++after;
      m.rms_after_transient += e2;
      m.max_abs_error_after_transient =
          m.max_abs_error_after_transient.cwiseMax(r.error.cwiseAbs());
      m.max_position_error_at_samples_after_transient_m =
          std::max(m.max_position_error_at_samples_after_transient_m, r.error.head<2>().norm());
      if (k + 1 < samples.size()) {
        m.max_position_error_between_samples_m =
            std::max(m.max_position_error_between_samples_m, r.max_position_error_between_m);
      }
      count_reversal(r.state.v_mps, last_sign_after, m.velocity_reversals_after_transient);
    }
  }
  m.mse /= static_cast<double>(samples.size());
  if (after > 0) {
    m.rms_after_transient = (m.rms_after_transient / after).cwiseSqrt();
  } else {
    // No sample after the transient (a run lost before it): no figure, not a perfect one.
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    m.rms_after_transient.setConstant(nan);
    m.max_abs_error_after_transient.setConstant(nan);
    m.max_position_error_at_samples_after_transient_m = nan;
    m.max_position_error_between_samples_m = nan;
  }
  std::sort(times.begin(), times.end());
  const auto at = [&](double q) {
    const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(times.size())) - 1);
    return times[std::min(i, times.size() - 1)];
  };
  m.compute_us_median = times[times.size() / 2];
  m.compute_us_p99 = at(0.99);
  m.compute_us_max = times.back();
  return m;
}

}  // namespace anpc::sim
