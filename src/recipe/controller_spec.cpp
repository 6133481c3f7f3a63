#include "anpc/recipe/controller_spec.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

namespace anpc::recipe {

namespace {
template <typename Enum, std::size_t N>
using Names = std::array<std::pair<Enum, std::string_view>, N>;

constexpr Names<ControllerKind, 3> kControllerNames{{{ControllerKind::Anpc, "anpc"},
                                                     {ControllerKind::Kanayama, "kanayama"},
                                                     {ControllerKind::LinearMpc, "linear-mpc"}}};
constexpr Names<PredictorKind, 2> kPredictorNames{
    {{PredictorKind::Neural, "neural"}, {PredictorKind::Nominal, "nominal"}}};
constexpr Names<FeedforwardKind, 3> kFeedforwardNames{
    {{FeedforwardKind::Neural, "neural"},
     {FeedforwardKind::ModelInverse, "model-inverse"},
     {FeedforwardKind::None, "none"}}};

template <typename Enum, std::size_t N>
std::string_view name_of(const Names<Enum, N>& names, Enum e) {
  for (const auto& [value, name] : names) {
    if (value == e) return name;
  }
  return "unknown";
}
template <typename Enum, std::size_t N>
std::optional<Enum> value_of(const Names<Enum, N>& names, std::string_view s) {
  for (const auto& [value, name] : names) {
    if (name == s) return value;
  }
  return std::nullopt;
}
}  // namespace

std::string_view to_string(ControllerKind k) { return name_of(kControllerNames, k); }
std::optional<ControllerKind> controller_kind_from_string(std::string_view s) {
  return value_of(kControllerNames, s);
}
std::string_view to_string(PredictorKind k) { return name_of(kPredictorNames, k); }
std::optional<PredictorKind> predictor_kind_from_string(std::string_view s) {
  return value_of(kPredictorNames, s);
}
std::string_view to_string(FeedforwardKind k) { return name_of(kFeedforwardNames, k); }
std::optional<FeedforwardKind> feedforward_kind_from_string(std::string_view s) {
  return value_of(kFeedforwardNames, s);
}

void ControllerSpec::apply_scenario(const sim::Scenario& s) {
  context = control::ControlContext::make(s.sample_time_s, s.robot.limits, context.motion,
                                          nominal_model.value_or(sim::nominal_model(s)),
                                          sim::estimator_settings(s));
  adaptation.position_noise_std_m = context.estimator.pose_std_position_m;
  // The time settings on the prediction step.
  if (anpc.prediction_step_s <= 0) {
    anpc.prediction_step_s = auto_prediction_step(s.sample_time_s, predictor);
  }
  const double step_s = anpc.prediction_step_s;
  constexpr int kMaxHorizon = 50;  // PredictiveSettings::validate's
  if (anpc.horizon == 0) {
    anpc.horizon = static_cast<int>(
        std::clamp(std::lround(horizon_s / step_s), 1L, static_cast<long>(kMaxHorizon)));
  }
  anpc.tail_steps = static_cast<int>(
      std::clamp(std::lround(tail_s / step_s), 0L, static_cast<long>(kMaxHorizon)));
  // The identifier adapts once per prediction step (ident::PostureIdentifier's phases).
  adaptation.gate_window = std::max(1.0, adapt_gate_window_s / step_s);
  adaptation.change_after_steps =
      adapt_change_after_s > 0.0 ? std::max(1.0, adapt_change_after_s / step_s) : 0.0;
  if (horizon_to_limits) {
    anpc.horizon = std::max(anpc.horizon, horizon_covering_limits(context.nominal, s.robot.limits,
                                                                  context.motion, step_s));
  }
}

double auto_prediction_step(double ts_s, PredictorKind predictor) {
  if (predictor == PredictorKind::Nominal || ts_s >= kAutoPredictionStep_s) return ts_s;
  return ts_s * static_cast<double>(std::max(1L, std::lround(kAutoPredictionStep_s / ts_s)));
}

double settling_time_at_limits(const plant::Parameters& nominal, const plant::TorqueLimits& limits,
                               const control::MotionLimits& motion) {
  if (!limits.active()) return 0.0;
  // The sum and the difference of the two torques both reach the sum of the two limits.
  const double torque_Nm = limits.max_abs_right_Nm + limits.max_abs_left_Nm;
  const double alpha_radps2 = nominal.angular_gain() * torque_Nm;
  const double a_mps2 = nominal.linear_gain() * torque_Nm;
  const double turn_s = 2.0 * std::sqrt(0.25 * std::numbers::pi / alpha_radps2);
  const double speed_s =
      std::isfinite(motion.max_speed_mps) ? 2.0 * motion.max_speed_mps / a_mps2 : 0.0;
  return std::max(turn_s, speed_s);
}

int horizon_covering_limits(const plant::Parameters& nominal, const plant::TorqueLimits& limits,
                            const control::MotionLimits& motion, double ts_s) {
  constexpr int kMaxHorizon = 50;  // the option's range (recipe/options.cpp)
  const double samples = std::ceil(settling_time_at_limits(nominal, limits, motion) / ts_s - 1e-9);
  return static_cast<int>(std::clamp(samples, 0.0, static_cast<double>(kMaxHorizon)));
}

ControllerSpec tuned_controller() { return ControllerSpec{}; }

ControllerSpec paper_controller() {
  ControllerSpec spec;
  control::PredictiveSettings& a = spec.anpc;
  // Q on the three pose errors and R on the torques (eq. 52), the paper's best of fig. 10, at
  // the paper's N = 5 at Ts = 0.5 s (the default horizon_s, 2.5 s; the weights are given for
  // 0.5 s, as the defaults' are).
  a.q = 0.01;
  a.q_theta = 0.01;
  a.r = 1.0;
  a.optimizer = control::Optimizer::Paper;
  // None of the terms the paper's cost does not have, no tail, no speed limits.
  spec.tail_s = 0.0;
  a.r_rate = 0.0;
  a.q_v = 0.0;
  a.q_omega = 0.0;
  spec.context.motion = control::MotionLimits::none();
  // Nor any of what the tuned recipe adds: no online adaptation, a horizon of the paper's length.
  spec.adaptation = ident::AdaptationSettings{};
  a.adapt_hold_at_limits = false;
  a.adapt_hold_error_m = std::numeric_limits<double>::infinity();
  spec.horizon_to_limits = false;
  return spec;
}

}  // namespace anpc::recipe
