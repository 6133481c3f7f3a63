#include "anpc/control/baselines/estimated_state.hpp"

namespace anpc::control::baselines {

EstimatedState::EstimatedState(const ControlContext& context)
    : model_(NominalPredictor::Settings{context.nominal, context.sample_time_s, 2}),
      estimator_(context.estimator, model_) {}

bool EstimatedState::update(const ControlInput& input) noexcept {
  const Status status = estimator_.update(input.measurement(), input.last_applied);
  const bool finite = estimator_.state().allFinite();
  if (estimator_.settings().kind == estimation::EstimatorKind::None) {
    return finite && input.measured_pose.allFinite();
  }
  return finite && status != Status::NonFinite;
}

}  // namespace anpc::control::baselines
