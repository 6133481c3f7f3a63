#include "anpc/control/context.hpp"

#include <cmath>
#include <stdexcept>

namespace anpc::control {

ControlContext ControlContext::make(double sample_time_s, const plant::TorqueLimits& limits,
                                    const MotionLimits& motion, const plant::Parameters& nominal,
                                    estimation::EstimatorSettings estimator) {
  estimator.sample_time_s = sample_time_s;
  estimator.nominal = nominal;
  return {sample_time_s, limits, motion, nominal, estimator};
}

void ControlContext::validate() const {
  if (!(std::isfinite(sample_time_s) && sample_time_s > 0)) {
    throw std::invalid_argument("sample_time_s must be positive");
  }
  limits.validate();
  motion.validate();
  nominal.validate();
  estimator.validate();
  if (estimator.sample_time_s != sample_time_s) {
    throw std::invalid_argument("the estimator's sample_time_s must be the context's");
  }
  if (estimator.nominal != nominal) {
    throw std::invalid_argument("the estimator's nominal model must be the context's");
  }
}

}  // namespace anpc::control
