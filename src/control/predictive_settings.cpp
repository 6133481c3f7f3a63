// The predictive controller's settings: the names of its choices and validate().
#include <cmath>
#include <cstdio>
#include <optional>
#include <string_view>

#include "anpc/control/predictive_settings.hpp"
#include "predictive_internal.hpp"

namespace anpc::control {

std::string_view to_string(Optimizer o) {
  switch (o) {
    case Optimizer::Paper:
      return "paper";
    case Optimizer::Gradient:
      return "gradient";
    case Optimizer::GaussNewton:
      return "gauss-newton";
    case Optimizer::GaussNewtonReusedHessian:
      return "gauss-newton-reused-hessian";
    case Optimizer::RealTimeIteration:
      return "rti";
  }
  return "unknown";
}

std::optional<Optimizer> optimizer_from_string(std::string_view name) {
  for (const Optimizer o : {Optimizer::Paper, Optimizer::Gradient, Optimizer::GaussNewton,
                            Optimizer::GaussNewtonReusedHessian, Optimizer::RealTimeIteration}) {
    if (to_string(o) == name) return o;
  }
  return std::nullopt;
}

std::string_view to_string(ApplyRule a) { return a == ApplyRule::First ? "first" : "last"; }

std::optional<ApplyRule> apply_rule_from_string(std::string_view s) {
  if (s == "first") return ApplyRule::First;
  if (s == "last") return ApplyRule::Last;
  return std::nullopt;
}

void PredictiveSettings::validate(double sample_time_s) const {
  using predictive_detail::require;
  require(std::isfinite(sample_time_s) && sample_time_s > 0, "sample_time_s must be positive");
  require(horizon >= 1 && horizon <= 50, "horizon must be in [1, 50]");
  require(tail_steps >= 0 && tail_steps <= 50, "tail_steps must be in [0, 50]");
  require(std::isfinite(prediction_step_s) && prediction_step_s >= 0,
          "prediction_step_s must be finite and >= 0");
  if (prediction_step_s > 0) {
    const double ratio = prediction_step_s / sample_time_s;
    char what[160];
    std::snprintf(what, sizeof what,
                  "prediction_step_s (%g s) must be a whole multiple of sample_time_s (%g s), at "
                  "most 1000 of it",
                  prediction_step_s, sample_time_s);
    require(ratio >= 1 - 1e-9 && ratio <= 1000 && std::abs(ratio - std::round(ratio)) < 1e-6, what);
    require(std::round(ratio) == 1 || optimizer != Optimizer::RealTimeIteration,
            "the real-time iteration needs prediction_step_s equal to sample_time_s");
  }
  require(std::isfinite(q) && q >= 0, "q must be finite and >= 0");
  require(std::isfinite(q_theta) && q_theta >= 0, "q_theta must be finite and >= 0");
  require(std::isfinite(r) && r >= 0, "r must be finite and >= 0");
  require(std::isfinite(r_rate) && r_rate >= 0, "r_rate must be finite and >= 0");
  require(q + q_theta > 0, "q and q_theta cannot both be 0");
  require(std::isfinite(weight_step_s) && weight_step_s >= 0,
          "weight_step_s must be finite and >= 0");
  require(std::isfinite(q_v) && q_v >= 0, "q_v must be finite and >= 0");
  require(std::isfinite(q_omega) && q_omega >= 0, "q_omega must be finite and >= 0");
  require(std::isfinite(motion_limit_weight) && motion_limit_weight >= 0,
          "motion_limit_weight must be finite and >= 0");
  require(max_iterations >= 0 && max_iterations <= 10000, "max_iterations must be in [0, 10000]");
  require(tolerance >= 0 && tolerance <= 1, "tolerance must be in [0, 1]");
  require(std::isfinite(paper_learning_rate) && paper_learning_rate > 0,
          "paper_learning_rate must be positive");
  require(std::isfinite(time_budget_us) && time_budget_us >= 0, "time_budget_us must be >= 0");
}

}  // namespace anpc::control
