#pragma once
// The option tables of a scenario file's keys (docs/scenarios.md), one per settings struct, in the
// form of recipe/options.hpp: the key, its type and range, and where it lives. The scenario
// reader and writer (apps/io/scenario_yaml.cpp, scenario_writer.cpp) loop over them, so that a
// key is written once, in its table row, beside its docs row (tests/recipe/options_test.cpp
// compares them). The keys that are not plain values of one struct (a trajectory's or a
// disturbance term's kind, the plant's engine and robot file, the per-wheel pairs, the optional
// duration and wheel radii, the seed, the name, the initial pose, the estimator's kind) are read
// and written by hand beside them (apps/io/scenario_yaml.cpp lists them with each section).

#include <span>
#include <string_view>

#include "anpc/estimation/state_estimator.hpp"
#include "anpc/excitation/prbs.hpp"
#include "anpc/plant/disturbance.hpp"
#include "anpc/plant/limits.hpp"
#include "anpc/plant/robot.hpp"
#include "anpc/plant/sensor.hpp"
#include "anpc/recipe/options.hpp"
#include "anpc/sim/scenario.hpp"
#include "anpc/trajectory/trajectory.hpp"

namespace anpc::recipe {

/// The accepted range of a scenario's numbers that the command line also sets.
struct NumberRange {
  double min, max;
};
inline constexpr NumberRange kSampleTimeRange{1e-4, 100.0};
inline constexpr NumberRange kDurationRange{0.0, 1e6};
inline constexpr NumberRange kTransientRange{0.0, 1e6};

/// The top level's plain numbers: sample_time_s, transient_s, lost_position_error_m,
/// slip_threshold_mps.
[[nodiscard]] std::span<const Option<sim::Scenario>> scenario_options();
/// The catalogue robot's M, I, L and r: `plant:` and each of `events:`.
[[nodiscard]] std::span<const Option<plant::Parameters>> robot_parameter_options();
/// The catalogue robot's panels_per_sample.
[[nodiscard]] std::span<const Option<plant::Robot::Settings>> robot_options();
/// The catalogue robot's drivetrain: actuator_time_constant_s and rk4_steps_per_panel (written
/// only when the drivetrain is not ideal).
[[nodiscard]] std::span<const Option<plant::Robot::Settings>> drivetrain_options();
/// `torque_limits:`.
[[nodiscard]] std::span<const Option<plant::TorqueLimits>> torque_limit_options();
/// `sensor:` and `sensor.encoders:`.
[[nodiscard]] std::span<const Option<plant::SensorSettings>> sensor_options();
[[nodiscard]] std::span<const Option<plant::EncoderSettings>> encoder_options();
/// `estimator:` besides its kind.
[[nodiscard]] std::span<const Option<estimation::EstimatorSettings>> estimator_options();
/// `excitation:`.
[[nodiscard]] std::span<const Option<excitation::PrbsSettings>> excitation_options();
/// A disturbance term besides its kind.
[[nodiscard]] std::span<const Option<plant::DisturbanceTerm>> disturbance_term_options();
/// Each trajectory kind's mapping besides its kind.
[[nodiscard]] std::span<const Option<trajectory::LemniscateSettings>> lemniscate_options();
[[nodiscard]] std::span<const Option<trajectory::SquareSettings>> square_options();
[[nodiscard]] std::span<const Option<trajectory::CircleSettings>> circle_options();
[[nodiscard]] std::span<const Option<trajectory::LineSettings>> line_options();

}  // namespace anpc::recipe
