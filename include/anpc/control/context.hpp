#pragma once
// What every controller is given about the robot and the loop it runs in, apart from its own
// tuning: the sample time, the torque and speed limits, what the model-based parts believe the
// robot is, and how the state is estimated from the measurements. One value of it is handed to
// each controller's constructor (PredictiveController, Kanayama, LinearMpc); their settings hold
// their tuning alone, and nothing of either is changed after construction.

#include "anpc/control/motion_limits.hpp"
#include "anpc/estimation/state_estimator.hpp"
#include "anpc/plant/robot.hpp"

namespace anpc::control {

struct ControlContext {
  double sample_time_s = 0.5;  ///< Ts the controller runs at
  plant::TorqueLimits limits;  ///< per-wheel |tau| limits every output keeps to
  /// The robot's speed limits (control/motion_limits.hpp); MotionLimits::none() has none, as the
  /// paper's controller had.
  MotionLimits motion;
  /// What the model-based parts believe the robot is: the torque stages, the nominal predictor
  /// of the estimator, limit_motion().
  plant::Parameters nominal;
  /// The state estimator between the measurements and the controller. Its sample time and
  /// nominal model are the context's: make() sets them, and validate() refuses a context whose
  /// estimator disagrees.
  estimation::EstimatorSettings estimator;

  /// The context of a loop at `sample_time_s` on `nominal`, with `estimator`'s noise model.
  [[nodiscard]] static ControlContext make(double sample_time_s, const plant::TorqueLimits& limits,
                                           const MotionLimits& motion,
                                           const plant::Parameters& nominal,
                                           estimation::EstimatorSettings estimator = {});
  /// Throws std::invalid_argument naming the setting.
  void validate() const;
};

}  // namespace anpc::control
