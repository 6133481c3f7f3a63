#include "anpc/recipe/controller_spec.hpp"

#include <array>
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
  anpc.motion = kanayama.motion = linear_mpc.motion = motion;
  anpc.sample_time_s = s.sample_time_s;
  anpc.limits = s.robot.limits;
  kanayama.sample_time_s = s.sample_time_s;
  kanayama.limits = s.robot.limits;
  kanayama.nominal = s.robot.parameters;
  linear_mpc.sample_time_s = s.sample_time_s;
  linear_mpc.limits = s.robot.limits;
  linear_mpc.nominal = s.robot.parameters;
  nominal = s.robot.parameters;
  const estimation::EstimatorSettings estimator = sim::estimator_settings(s);
  anpc.estimator = estimator;
  kanayama.estimator = estimator;
  linear_mpc.estimator = estimator;
}

ControllerSpec tuned_controller() {
  ControllerSpec spec;
  spec.anpc.horizon = 5;
  spec.anpc.tail_steps = 2;
  spec.anpc.q = 100.0;
  spec.anpc.q_theta = 1.0;
  spec.anpc.r = 0.1;
  spec.anpc.r_rate = 1.0;
  spec.anpc.q_v = 100.0;
  spec.anpc.optimizer = control::Optimizer::GaussNewton;
  spec.anpc.max_iterations = 20;
  return spec;
}

ControllerSpec paper_controller() {
  ControllerSpec spec;
  // Q on the three pose errors and R on the torques (eq. 52), the paper's best of fig. 10.
  spec.anpc.horizon = 5;
  spec.anpc.tail_steps = 0;
  spec.anpc.q = 0.01;
  spec.anpc.q_theta = 0.01;
  spec.anpc.r = 1.0;
  spec.anpc.r_rate = 0.0;
  spec.anpc.q_v = 0.0;
  spec.anpc.q_omega = 0.0;
  spec.anpc.optimizer = control::Optimizer::Paper;
  spec.motion = control::MotionLimits::none();
  return spec;
}

}  // namespace anpc::recipe
