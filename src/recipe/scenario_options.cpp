#include "anpc/recipe/scenario_options.hpp"

#include <array>
#include <limits>

namespace anpc::recipe {

namespace {
using options::boolean;
using options::integer;
using options::number;
using options::numbers;
constexpr double kUnlimited = std::numeric_limits<double>::infinity();
constexpr double kAnyValue = 1e9;  // "any value of the quantity"

using ScenarioT = sim::Scenario;
const std::array kScenarioOptions{
    number<ScenarioT>("sample_time_s", {}, "Ts, the control sample time [s]", kSampleTimeRange.min,
                      kSampleTimeRange.max,
                      [](ScenarioT& s) -> double& { return s.sample_time_s; }),
    number<ScenarioT>("transient_s", {}, "the start the metrics after the transient leave out [s]",
                      kTransientRange.min, kTransientRange.max,
                      [](ScenarioT& s) -> double& { return s.transient_s; }),
    number<ScenarioT>("lost_position_error_m", {},
                      "the position error at which a run is lost and stops [m]", 1e-6, kUnlimited,
                      [](ScenarioT& s) -> double& { return s.lost_position_error_m; }),
    number<ScenarioT>("slip_threshold_mps", {},
                      "a wheel slips when its contact speed exceeds this [m/s]", 1e-6, 1e3,
                      [](ScenarioT& s) -> double& { return s.slip_threshold_mps; }),
};

using ParametersT = plant::Parameters;
const std::array kRobotParameterOptions{
    number<ParametersT>("mass_kg", {}, "M, the robot's mass [kg]", 1e-6, kAnyValue,
                        [](ParametersT& s) -> double& { return s.mass_kg; }),
    number<ParametersT>("inertia_kgm2", {}, "I, its yaw inertia [kg m^2]", 1e-9, kAnyValue,
                        [](ParametersT& s) -> double& { return s.inertia_kgm2; }),
    number<ParametersT>("axle_length_m", {}, "L, the distance between the wheels [m]", 1e-6,
                        kAnyValue, [](ParametersT& s) -> double& { return s.axle_length_m; }),
    number<ParametersT>("wheel_radius_m", {}, "r, the wheel radius [m]", 1e-6, kAnyValue,
                        [](ParametersT& s) -> double& { return s.wheel_radius_m; }),
};

using RobotT = plant::Robot::Settings;
const std::array kRobotOptions{
    integer<RobotT>("panels_per_sample", {}, "integration panels per sample", 1, 10000,
                    [](RobotT& s) -> int& { return s.panels_per_sample; }),
};
const std::array kDrivetrainOptions{
    number<RobotT>("actuator_time_constant_s", {}, "the motors' first-order lag [s]", 0.0, 1e3,
                   [](RobotT& s) -> double& { return s.drivetrain.actuator_time_constant_s; }),
    integer<RobotT>("rk4_steps_per_panel", {}, "RK4 steps per panel of the drivetrain", 1, 10000,
                    [](RobotT& s) -> int& { return s.rk4_steps_per_panel; }),
};

using LimitsT = plant::TorqueLimits;
const std::array kTorqueLimitOptions{
    number<LimitsT>("right_Nm", {}, "|tau_R| limit [N m]", 1e-9, kUnlimited,
                    [](LimitsT& s) -> double& { return s.max_abs_right_Nm; }),
    number<LimitsT>("left_Nm", {}, "|tau_L| limit [N m]", 1e-9, kUnlimited,
                    [](LimitsT& s) -> double& { return s.max_abs_left_Nm; }),
};

using SensorT = plant::SensorSettings;
const std::array kSensorOptions{
    number<SensorT>("noise_std_position_m", {}, "noise on x and y [m]", 0.0, 100.0,
                    [](SensorT& s) -> double& { return s.noise_std_position_m; }),
    number<SensorT>("noise_std_heading_rad", {}, "noise on theta [rad]", 0.0, 100.0,
                    [](SensorT& s) -> double& { return s.noise_std_heading_rad; }),
    integer<SensorT>("delay_samples", {}, "the pose arrives this many samples late", 0, 1000,
                     [](SensorT& s) -> int& { return s.delay_samples; }),
    number<SensorT>("dropout_probability", {}, "chance that a sample's pose is lost", 0.0, 0.99,
                    [](SensorT& s) -> double& { return s.dropout_probability; }),
};

using EncodersT = plant::EncoderSettings;
const std::array kEncoderOptions{
    number<EncodersT>("noise_std_radps", {}, "noise on each wheel's speed [rad/s]", 0.0, 1e3,
                      [](EncodersT& s) -> double& { return s.noise_std_radps; }),
    integer<EncodersT>("counts_per_revolution", {}, "quantisation; 0: none", 0, 100000000,
                       [](EncodersT& s) -> int& { return s.counts_per_revolution; }),
};

using EstimatorT = estimation::EstimatorSettings;
const std::array kEstimatorOptions{
    boolean<EstimatorT>("use_encoders", {}, "fuse the wheel speeds when there are encoders",
                        [](EstimatorT& s) -> bool& { return s.use_encoders; }),
    number<EstimatorT>(
        "process_linear_acceleration_std_mps2", {}, "process noise on v_dot [m/s^2]", 0.0, 1e3,
        [](EstimatorT& s) -> double& { return s.process_linear_acceleration_std_mps2; }),
    number<EstimatorT>(
        "process_angular_acceleration_std_radps2", {}, "process noise on omega_dot [rad/s^2]", 0.0,
        1e3, [](EstimatorT& s) -> double& { return s.process_angular_acceleration_std_radps2; }),
    number<EstimatorT>("process_position_std_m", {}, "model error on x, y per sample [m]", 0.0,
                       100.0, [](EstimatorT& s) -> double& { return s.process_position_std_m; }),
    number<EstimatorT>("process_heading_std_rad", {}, "model error on theta per sample [rad]", 0.0,
                       100.0, [](EstimatorT& s) -> double& { return s.process_heading_std_rad; }),
    number<EstimatorT>("initial_position_std_m", {}, "the start's uncertainty on x, y [m]", 0.0,
                       100.0, [](EstimatorT& s) -> double& { return s.initial_position_std_m; }),
    number<EstimatorT>("initial_heading_std_rad", {}, "the start's uncertainty on theta [rad]", 0.0,
                       100.0, [](EstimatorT& s) -> double& { return s.initial_heading_std_rad; }),
};

using ExcitationT = excitation::PrbsSettings;
const std::array kExcitationOptions{
    number<ExcitationT>("sample_time_s", {}, "the PRBS holds each value this long [s]", 1e-4, 1e4,
                        [](ExcitationT& s) -> double& { return s.sample_time_s; }),
    numbers<ExcitationT>("amplitude_Nm", "each channel is offset +/- this (right, left) [N m]", 2,
                         0.0, kAnyValue,
                         [](ExcitationT& s) -> double* { return s.amplitude_Nm.data(); }),
    numbers<ExcitationT>("offset_Nm", "the mean level (right, left) [N m]", 2, -kAnyValue,
                         kAnyValue, [](ExcitationT& s) -> double* { return s.offset_Nm.data(); }),
    number<ExcitationT>("switch_probability", {}, "chance that a channel flips at a PRBS sample",
                        1e-6, 1.0, [](ExcitationT& s) -> double& { return s.switch_probability; }),
    integer<ExcitationT>("min_hold_samples", {}, "a value is held at least this many PRBS samples",
                         1, 1000000, [](ExcitationT& s) -> int& { return s.min_hold_samples; }),
};

using TermT = plant::DisturbanceTerm;
const std::array kDisturbanceTermOptions{
    number<TermT>("amplitude", {}, "a constant's or a step's value, a sinusoid's peak", -kAnyValue,
                  kAnyValue, [](TermT& s) -> double& { return s.amplitude; }),
    number<TermT>("frequency_radps", {}, "a sinusoid's frequency [rad/s]", 0.0, kAnyValue,
                  [](TermT& s) -> double& { return s.frequency_radps; }),
    number<TermT>("phase_rad", {}, "a sinusoid's phase [rad]", -kAnyValue, kAnyValue,
                  [](TermT& s) -> double& { return s.phase_rad; }),
    number<TermT>("start_s", {}, "a step's time [s]", -kAnyValue, kAnyValue,
                  [](TermT& s) -> double& { return s.start_s; }),
};

using LemniscateT = trajectory::LemniscateSettings;
const std::array kLemniscateOptions{
    number<LemniscateT>("center_x_m", {}, "[m]", -kAnyValue, kAnyValue,
                        [](LemniscateT& s) -> double& { return s.center_x_m; }),
    number<LemniscateT>("center_y_m", {}, "[m]", -kAnyValue, kAnyValue,
                        [](LemniscateT& s) -> double& { return s.center_y_m; }),
    number<LemniscateT>("amplitude_x_m", {}, "[m]", -kAnyValue, kAnyValue,
                        [](LemniscateT& s) -> double& { return s.amplitude_x_m; }),
    number<LemniscateT>("amplitude_y_m", {}, "[m]", -kAnyValue, kAnyValue,
                        [](LemniscateT& s) -> double& { return s.amplitude_y_m; }),
    number<LemniscateT>("period_s", {}, "one lap [s]", 1e-3, kAnyValue,
                        [](LemniscateT& s) -> double& { return s.period_s; }),
};

using SquareT = trajectory::SquareSettings;
const std::array kSquareOptions{
    number<SquareT>("origin_x_m", {}, "[m]", -kAnyValue, kAnyValue,
                    [](SquareT& s) -> double& { return s.origin_x_m; }),
    number<SquareT>("origin_y_m", {}, "[m]", -kAnyValue, kAnyValue,
                    [](SquareT& s) -> double& { return s.origin_y_m; }),
    number<SquareT>("side_m", {}, "[m]", 1e-6, kAnyValue,
                    [](SquareT& s) -> double& { return s.side_m; }),
    number<SquareT>("speed_mps", {}, "[m/s]", 1e-6, kAnyValue,
                    [](SquareT& s) -> double& { return s.speed_mps; }),
};

using CircleT = trajectory::CircleSettings;
const std::array kCircleOptions{
    number<CircleT>("center_x_m", {}, "[m]", -kAnyValue, kAnyValue,
                    [](CircleT& s) -> double& { return s.center_x_m; }),
    number<CircleT>("center_y_m", {}, "[m]", -kAnyValue, kAnyValue,
                    [](CircleT& s) -> double& { return s.center_y_m; }),
    number<CircleT>("radius_m", {}, "[m]", 1e-6, kAnyValue,
                    [](CircleT& s) -> double& { return s.radius_m; }),
    number<CircleT>("period_s", {}, "one lap [s]", 1e-3, kAnyValue,
                    [](CircleT& s) -> double& { return s.period_s; }),
    number<CircleT>("phase_rad", {}, "where on the circle it starts [rad]", -kAnyValue, kAnyValue,
                    [](CircleT& s) -> double& { return s.phase_rad; }),
};

using LineT = trajectory::LineSettings;
const std::array kLineOptions{
    number<LineT>("start_x_m", {}, "[m]", -kAnyValue, kAnyValue,
                  [](LineT& s) -> double& { return s.start_x_m; }),
    number<LineT>("start_y_m", {}, "[m]", -kAnyValue, kAnyValue,
                  [](LineT& s) -> double& { return s.start_y_m; }),
    number<LineT>("heading_rad", {}, "[rad]", -kAnyValue, kAnyValue,
                  [](LineT& s) -> double& { return s.heading_rad; }),
    number<LineT>("speed_mps", {}, "[m/s]", 1e-6, kAnyValue,
                  [](LineT& s) -> double& { return s.speed_mps; }),
    number<LineT>("length_m", {}, "one lap's length [m]", 1e-6, kAnyValue,
                  [](LineT& s) -> double& { return s.length_m; }),
};
}  // namespace

std::span<const Option<sim::Scenario>> scenario_options() { return kScenarioOptions; }
std::span<const Option<plant::Parameters>> robot_parameter_options() {
  return kRobotParameterOptions;
}
std::span<const Option<plant::Robot::Settings>> robot_options() { return kRobotOptions; }
std::span<const Option<plant::Robot::Settings>> drivetrain_options() { return kDrivetrainOptions; }
std::span<const Option<plant::TorqueLimits>> torque_limit_options() { return kTorqueLimitOptions; }
std::span<const Option<plant::SensorSettings>> sensor_options() { return kSensorOptions; }
std::span<const Option<plant::EncoderSettings>> encoder_options() { return kEncoderOptions; }
std::span<const Option<estimation::EstimatorSettings>> estimator_options() {
  return kEstimatorOptions;
}
std::span<const Option<excitation::PrbsSettings>> excitation_options() {
  return kExcitationOptions;
}
std::span<const Option<plant::DisturbanceTerm>> disturbance_term_options() {
  return kDisturbanceTermOptions;
}
std::span<const Option<trajectory::LemniscateSettings>> lemniscate_options() {
  return kLemniscateOptions;
}
std::span<const Option<trajectory::SquareSettings>> square_options() { return kSquareOptions; }
std::span<const Option<trajectory::CircleSettings>> circle_options() { return kCircleOptions; }
std::span<const Option<trajectory::LineSettings>> line_options() { return kLineOptions; }

}  // namespace anpc::recipe
