// The predictive controller's settings: the names of its choices and validate().
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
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

namespace {
using PredictiveRow = PredictiveSettings;
// Each choice's names are its enum's own to_string, so that a name is written once.
const std::array kOptimizers{
    to_string(Optimizer::Paper), to_string(Optimizer::Gradient), to_string(Optimizer::GaussNewton),
    to_string(Optimizer::GaussNewtonReusedHessian), to_string(Optimizer::RealTimeIteration)};
const std::array kApplyRules{to_string(ApplyRule::First), to_string(ApplyRule::Last)};
const std::array kPredictiveOptions{
    options::number<PredictiveRow>(
        "weight_step_s", "--weight-step",
        "the step anpc's weights are given for [s]: at another prediction step they are "
        "scaled so that the cost is the same time integral; 0: per prediction step",
        0.0, kUnbounded, [](PredictiveRow& s) -> double& { return s.weight_step_s; }),
    options::choice<PredictiveRow>(
        "optimizer", "--optimizer",
        "anpc's optimiser: paper, gradient, gauss-newton, gauss-newton-reused-hessian or rti "
        "(one Gauss-Newton step per sample, real-time iteration)",
        kOptimizers, [](const PredictiveRow& s) { return to_string(s.optimizer); },
        [](PredictiveRow& s, std::string_view n) { s.optimizer = *optimizer_from_string(n); }),
    options::number<PredictiveRow>("q", "--q", "weight Q on the position errors [1/m^2]", 0.0,
                                   kUnbounded, [](PredictiveRow& s) -> double& { return s.q; }),
    options::number<PredictiveRow>("q_theta", "--q-theta",
                                   "weight on the orientation error [1/rad^2]", 0.0, kUnbounded,
                                   [](PredictiveRow& s) -> double& { return s.q_theta; }),
    options::number<PredictiveRow>("r", "--r", "weight R on the feedback torques [1/(N m)^2]", 0.0,
                                   kUnbounded, [](PredictiveRow& s) -> double& { return s.r; }),
    options::number<PredictiveRow>(
        "r_rate", "--r-rate", "weight on the torque rate [1/(N m)^2] (not in the paper)", 0.0,
        kUnbounded, [](PredictiveRow& s) -> double& { return s.r_rate; }),
    options::number<PredictiveRow>(
        "q_v", "--q-v",
        "weight on each predicted sample's speed error (v_r - v)^2 [s^2/m^2] (not in the "
        "paper)",
        0.0, kUnbounded, [](PredictiveRow& s) -> double& { return s.q_v; }),
    options::number<PredictiveRow>(
        "q_omega", "--q-omega",
        "weight on each predicted sample's (omega_r - omega)^2 [s^2/rad^2] (not in the "
        "paper)",
        0.0, kUnbounded, [](PredictiveRow& s) -> double& { return s.q_omega; }),
    options::number<PredictiveRow>(
        "speed_weight_after_start", "--speed-weight-after-start",
        "q_v and q_omega once the start is over, as a fraction of their value over it (rti "
        "and a late pose: always 1)",
        0.0, 1.0, [](PredictiveRow& s) -> double& { return s.speed_weight_after_start; }),
    options::number<PredictiveRow>(
        "start_radius_m", "--start-radius",
        "the start lasts until the robot first comes within this of the reference [m] "
        "(.inf: no start; the speed weights' switch)",
        0.0, std::numeric_limits<double>::infinity(),
        [](PredictiveRow& s) -> double& { return s.start_radius_m; }),
    options::number<PredictiveRow>(
        "motion_limit_weight", "--motion-limit-weight",
        "anpc: weight on each predicted sample's speed beyond the limits [s^2/m^2] (0: only "
        "the applied torque keeps them)",
        0.0, kUnbounded, [](PredictiveRow& s) -> double& { return s.motion_limit_weight; }),
    options::integer<PredictiveRow>("max_iterations", "--max-iterations",
                                    "optimiser iterations per step at most", 0, 10000,
                                    [](PredictiveRow& s) -> int& { return s.max_iterations; }),
    options::number<PredictiveRow>(
        "tolerance", "--tolerance", "stop when an iteration lowers J by less than this fraction",
        0.0, 1.0, [](PredictiveRow& s) -> double& { return s.tolerance; }),
    options::number<PredictiveRow>(
        "paper_learning_rate", "--paper-learning-rate",
        "the paper optimiser's step eta (eqs. 55-58)", 1e-12, kUnbounded,
        [](PredictiveRow& s) -> double& { return s.paper_learning_rate; }),
    options::choice<PredictiveRow>(
        "apply", "--apply", "first (receding horizon) or last (literal eq. 75)", kApplyRules,
        [](const PredictiveRow& s) { return to_string(s.apply); },
        [](PredictiveRow& s, std::string_view n) { s.apply = *apply_rule_from_string(n); }),
    options::number<PredictiveRow>("time_budget_us", "--time-budget-us",
                                   "stop optimising after this long per step [us] (0: no budget)",
                                   0.0, 1e9,
                                   [](PredictiveRow& s) -> double& { return s.time_budget_us; }),
    options::boolean<PredictiveRow>(
        "warm_start", "--warm-start",
        "start from the last solution shifted by one sample (true/false)",
        [](PredictiveRow& s) -> bool& { return s.warm_start; }),
    options::boolean<PredictiveRow>(
        "adapt_hold_at_limits", "--adapt-hold-at-limits",
        "no adaptation from a sample whose torques were at the torque limits or changed "
        "by the speed limits (true/false)",
        [](PredictiveRow& s) -> bool& { return s.adapt_hold_at_limits; }),
    options::number<PredictiveRow>(
        "adapt_hold_error_m", "--adapt-hold-error",
        "no adaptation over the start's transient, until the robot first comes within this "
        "of the reference [m] (.inf: no such hold)",
        0.0, std::numeric_limits<double>::infinity(),
        [](PredictiveRow& s) -> double& { return s.adapt_hold_error_m; }),
};
}  // namespace

std::span<const Option<PredictiveSettings>> predictive_options() { return kPredictiveOptions; }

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
  check_options(predictive_options(), *this, "predictive controller");
  require(q + q_theta > 0, "q and q_theta cannot both be 0");
}

}  // namespace anpc::control
