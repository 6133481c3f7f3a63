#include "anpc/control/baselines/estimated_state.hpp"

namespace anpc::control::baselines {

EstimatedState::EstimatedState(const estimation::EstimatorSettings& settings)
    : model_(NominalPredictor::Settings{settings.nominal, settings.sample_time_s, 2}),
      estimator_(settings, model_) {}

bool EstimatedState::update(const ControlInput& input) noexcept {
  const Status status = estimator_.update(input.measurement(), input.last_applied);
  const bool finite = estimator_.state().allFinite();
  if (estimator_.settings().kind == estimation::EstimatorKind::None) {
    return finite && input.measured_pose.allFinite();
  }
  return finite && status != Status::NonFinite;
}

}  // namespace anpc::control::baselines
