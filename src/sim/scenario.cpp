#include "anpc/sim/scenario.hpp"

#include <cstdio>
#include <stdexcept>
#include <utility>

namespace anpc::sim {

std::string_view to_string(TrajectorySpec::Kind kind) {
  switch (kind) {
    case TrajectorySpec::Kind::Lemniscate:
      return "lemniscate";
    case TrajectorySpec::Kind::Square:
      return "square";
    case TrajectorySpec::Kind::Circle:
      return "circle";
    case TrajectorySpec::Kind::Line:
      return "line";
    case TrajectorySpec::Kind::File:
      return "file";
  }
  return "unknown";
}

std::optional<TrajectorySpec::Kind> trajectory_kind_from_string(std::string_view s) {
  for (auto k :
       {TrajectorySpec::Kind::Lemniscate, TrajectorySpec::Kind::Square,
        TrajectorySpec::Kind::Circle, TrajectorySpec::Kind::Line, TrajectorySpec::Kind::File}) {
    if (s == to_string(k)) return k;
  }
  return std::nullopt;
}

Scenario paper_lemniscate() {
  Scenario s;
  s.name = "lemniscate";
  s.trajectory.kind = TrajectorySpec::Kind::Lemniscate;
  s.duration_s = 50.0;
  s.initial_pose = trajectory::Lemniscate::paper_initial_pose();
  s.robot.disturbance = plant::Disturbance::paper();
  return s;
}

Scenario paper_square() {
  Scenario s;
  s.name = "square";
  s.trajectory.kind = TrajectorySpec::Kind::Square;
  s.duration_s = 80.0;
  s.initial_pose = trajectory::Square::paper_initial_pose();
  s.robot.disturbance = plant::Disturbance::paper();
  return s;
}

std::unique_ptr<trajectory::Trajectory> make_trajectory(const TrajectorySpec& spec) {
  switch (spec.kind) {
    case TrajectorySpec::Kind::Lemniscate:
      return std::make_unique<trajectory::Lemniscate>(spec.lemniscate);
    case TrajectorySpec::Kind::Square:
      return std::make_unique<trajectory::Square>(spec.square);
    case TrajectorySpec::Kind::Circle:
      return std::make_unique<trajectory::Circle>(spec.circle);
    case TrajectorySpec::Kind::Line:
      return std::make_unique<trajectory::Line>(spec.line);
    case TrajectorySpec::Kind::File:
      break;
  }
  throw std::invalid_argument("a file trajectory is loaded by the caller");
}

Pose initial_pose(const Scenario& s, const trajectory::Trajectory& reference) {
  if (s.initial_pose) return *s.initial_pose;
  if (s.trajectory.kind == TrajectorySpec::Kind::Lemniscate) {
    return trajectory::Lemniscate::paper_initial_pose();
  }
  if (s.trajectory.kind == TrajectorySpec::Kind::Square) {
    return trajectory::Square::paper_initial_pose();
  }
  return reference.pose(0.0);
}

double duration(const Scenario& s, const trajectory::Trajectory& reference) {
  return s.duration_s ? *s.duration_s : reference.lap_s();
}

void use_mujoco_robot(Scenario& s, plant::MujocoSettings robot) {
  const plant::MujocoRobotDescription d = plant::describe_mujoco_robot(robot);
  s.engine.engine = plant::Engine::Mujoco;
  s.engine.mujoco = std::move(robot);
  s.robot.parameters = d.parameters;
  s.robot.limits = s.robot.limits.tightest(d.limits);
}

plant::Parameters nominal_model(const Scenario& s) {
  return s.engine.engine == plant::Engine::Mujoco ? s.robot.parameters : plant::Parameters{};
}

estimation::EstimatorSettings estimator_settings(const Scenario& s) {
  const estimation::EstimatorSettings from_sensor =
      estimation::EstimatorSettings::from_sensor(s.sensor, s.sample_time_s, nominal_model(s));
  estimation::EstimatorSettings e = s.estimator;
  e.kind = s.estimator_kind.value_or(from_sensor.kind);
  e.sample_time_s = from_sensor.sample_time_s;
  e.delay_samples = from_sensor.delay_samples;
  e.pose_std_position_m = from_sensor.pose_std_position_m;
  e.pose_std_heading_rad = from_sensor.pose_std_heading_rad;
  e.wheel_speed_std_radps = from_sensor.wheel_speed_std_radps;
  e.counts_per_revolution = from_sensor.counts_per_revolution;
  e.nominal = from_sensor.nominal;
  return e;
}

void require_sample_count(double duration_s, double sample_time_s) {
  const double samples = duration_s / sample_time_s;
  if (samples <= kMostSamples) return;
  char what[240];
  std::snprintf(what, sizeof what,
                "a run of %g s at a sample time of %g s is %.3g samples, more than the %.0f a run "
                "may have: shorten duration_s or lengthen sample_time_s",
                duration_s, sample_time_s, samples, kMostSamples);
  throw std::invalid_argument(what);
}

ClosedLoopSettings closed_loop_settings(const Scenario& s,
                                        const trajectory::Trajectory& reference) {
  ClosedLoopSettings c;
  c.sample_time_s = s.sample_time_s;
  c.duration_s = duration(s, reference);
  require_sample_count(c.duration_s, c.sample_time_s);
  c.initial_pose = initial_pose(s, reference);
  c.transient_s = s.transient_s;
  c.lost_position_error_m = s.lost_position_error_m;
  c.slip_threshold_mps = s.slip_threshold_mps;
  c.robot = s.robot;
  c.engine = s.engine;
  c.sensor = s.sensor;
  c.sensor.seed = s.seed * 0x9E3779B97F4A7C15ull + 1;  // a stream of its own, fixed by the seed
  return c;
}

}  // namespace anpc::sim
