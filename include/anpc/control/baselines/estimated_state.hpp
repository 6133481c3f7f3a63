#pragma once
// What the classical baselines control on: the pose and velocity (v, omega) that a state
// estimator (estimation::StateEstimator) makes of the measurements, on the nominal physics model
// (control::NominalPredictor), so that they see only what the sensor gives, as the predictive
// controller does. With EstimatorKind::None the velocity comes from the last two measured poses.

#include "anpc/control/context.hpp"
#include "anpc/control/controller.hpp"
#include "anpc/control/nominal_predictor.hpp"
#include "anpc/estimation/state_estimator.hpp"

namespace anpc::control::baselines {

class EstimatedState {
 public:
  /// The context's estimator on its nominal model at its sample time. Throws
  /// std::invalid_argument on bad settings.
  explicit EstimatedState(const ControlContext& context);
  EstimatedState(const EstimatedState&) = delete;
  EstimatedState& operator=(const EstimatedState&) = delete;

  void reset(const Pose& initial_pose) { estimator_.reset(initial_pose); }
  /// Feeds one sample's measurement. True when the pose and velocity are usable: always after
  /// a finite estimate from the EKF, and only with a measured pose without one.
  bool update(const ControlInput& input) noexcept;
  /// A baseline's step: the estimate from the input, then `law(pose, velocity)` (which fills
  /// `output` and returns its status); without a usable estimate, zero torque and InvalidInput.
  template <typename Law>
  Status estimate_then(const ControlInput& input, ControlOutput& output, Law&& law) noexcept {
    if (!update(input)) {
      output = ControlOutput{};
      output.status = Status::InvalidInput;
    } else {
      output.status = law(pose(), velocity());
    }
    output.estimated_pose = pose();
    return output.status;
  }
  [[nodiscard]] Pose pose() const { return estimator_.pose(); }
  [[nodiscard]] Eigen::Vector2d velocity() const { return estimator_.state().segment<2>(3); }
  [[nodiscard]] const estimation::StateEstimator& estimator() const { return estimator_; }

 private:
  NominalPredictor model_;
  estimation::StateEstimator estimator_;
};

}  // namespace anpc::control::baselines
