#include "cli/controller_spec.hpp"

#include <limits>

#include "anpc/control/nominal_predictor.hpp"
#include "io/error.hpp"

namespace anpc::cli {

std::string_view to_string(ControllerKind k) {
  switch (k) {
    case ControllerKind::Anpc:
      return "anpc";
    case ControllerKind::Kanayama:
      return "kanayama";
    case ControllerKind::LinearMpc:
      return "linear-mpc";
  }
  return "unknown";
}
std::string_view to_string(PredictorKind k) {
  return k == PredictorKind::Neural ? "neural" : "nominal";
}
std::string_view to_string(FeedforwardKind k) {
  switch (k) {
    case FeedforwardKind::Neural:
      return "neural";
    case FeedforwardKind::ModelInverse:
      return "model-inverse";
    case FeedforwardKind::None:
      return "none";
  }
  return "unknown";
}

ControllerSpec default_controller_spec() {
  ControllerSpec spec;
  // From the sweep of docs/control.md: smooth (no reversals, no ripple between samples) on both
  // of the paper's cases at N = 1 and N = 5, and below the paper's MSE in all twelve figures.
  spec.anpc.horizon = 5;
  spec.anpc.tail_steps = 2;
  spec.anpc.q = 100.0;
  spec.anpc.q_theta = 1.0;
  spec.anpc.r = 0.1;
  spec.anpc.r_rate = 1.0;
  // The speed error of each predicted sample: no reversal and at most twice the reference's
  // speed from the paper's starts and from 0.5 m / 45 degrees off (docs/control.md, "A start a
  // robot can take"); with the speed limits of control::MotionLimits' defaults.
  spec.anpc.q_v = 100.0;
  spec.anpc.optimizer = control::Optimizer::GaussNewton;
  spec.anpc.max_iterations = 20;
  return spec;
}

namespace {
template <typename Enum, std::size_t N>
Enum choose(const io::YamlReader& r, const std::string& key, Enum fallback,
            const std::pair<const char*, Enum> (&options)[N]) {
  const auto value = r.string(key);
  if (!value) return fallback;
  std::string list;
  for (const auto& [name, e] : options) {
    if (*value == name) return e;
    list += (list.empty() ? "" : ", ") + std::string(name);
  }
  throw r.error(key, "expected one of: " + list + ", got '" + *value + "'");
}
constexpr double kBig = 1e12;
}  // namespace

void ControllerSpec::read(const io::YamlReader& r) {
  r.allow_only({"kind",
                "predictor",
                "feedforward",
                "horizon",
                "tail_steps",
                "optimizer",
                "q",
                "q_theta",
                "r",
                "r_rate",
                "q_v",
                "q_omega",
                "max_speed_mps",
                "max_reverse_speed_mps",
                "motion_limit_weight",
                "max_angular_speed_radps",
                "max_iterations",
                "tolerance",
                "paper_learning_rate",
                "apply",
                "time_budget_us",
                "warm_start",
                "reuse_hessian",
                "adapt",
                "adapt_feedforward",
                "kanayama",
                "linear_mpc"});
  adaptation.enabled = r.boolean("adapt").value_or(adaptation.enabled);
  adapt_feedforward = r.boolean("adapt_feedforward").value_or(adapt_feedforward);
  adaptation.forgetting = r.number_or("adapt_forgetting", adaptation.forgetting, 1e-3, 1.0);
  adaptation.initial_covariance =
      r.number_or("adapt_initial_covariance", adaptation.initial_covariance, 1e-12, 1e6);
  kind = choose(
      r, "kind", kind,
      {std::pair{"anpc", ControllerKind::Anpc}, std::pair{"kanayama", ControllerKind::Kanayama},
       std::pair{"linear-mpc", ControllerKind::LinearMpc}});
  predictor = choose(
      r, "predictor", predictor,
      {std::pair{"neural", PredictorKind::Neural}, std::pair{"nominal", PredictorKind::Nominal}});
  feedforward = choose(r, "feedforward", feedforward,
                       {std::pair{"neural", FeedforwardKind::Neural},
                        std::pair{"model-inverse", FeedforwardKind::ModelInverse},
                        std::pair{"none", FeedforwardKind::None}});
  anpc.horizon = static_cast<int>(r.integer("horizon", 1, 50).value_or(anpc.horizon));
  anpc.tail_steps = static_cast<int>(r.integer("tail_steps", 0, 50).value_or(anpc.tail_steps));
  anpc.optimizer = choose(
      r, "optimizer", anpc.optimizer,
      {std::pair{"paper", control::Optimizer::Paper},
       std::pair{"gradient", control::Optimizer::Gradient},
       std::pair{"gauss-newton", control::Optimizer::GaussNewton},
       std::pair{"gauss-newton-reused-hessian", control::Optimizer::GaussNewtonReusedHessian}});
  anpc.q = r.number_or("q", anpc.q, 0.0, kBig);
  anpc.q_theta = r.number_or("q_theta", anpc.q_theta, 0.0, kBig);
  anpc.r = r.number_or("r", anpc.r, 0.0, kBig);
  anpc.r_rate = r.number_or("r_rate", anpc.r_rate, 0.0, kBig);
  anpc.q_v = r.number_or("q_v", anpc.q_v, 0.0, kBig);
  anpc.q_omega = r.number_or("q_omega", anpc.q_omega, 0.0, kBig);
  anpc.motion_limit_weight =
      r.number_or("motion_limit_weight", anpc.motion_limit_weight, 0.0, kBig);
  control::MotionLimits motion_limits = motion();
  constexpr double inf = std::numeric_limits<double>::infinity();
  motion_limits.max_speed_mps =
      r.number_or("max_speed_mps", motion_limits.max_speed_mps, 1e-6, inf);
  motion_limits.max_reverse_speed_mps =
      r.number_or("max_reverse_speed_mps", motion_limits.max_reverse_speed_mps, 0.0, inf);
  motion_limits.max_angular_speed_radps =
      r.number_or("max_angular_speed_radps", motion_limits.max_angular_speed_radps, 1e-6, inf);
  set_motion(motion_limits);
  anpc.max_iterations =
      static_cast<int>(r.integer("max_iterations", 0, 10000).value_or(anpc.max_iterations));
  anpc.tolerance = r.number_or("tolerance", anpc.tolerance, 0.0, 1.0);
  anpc.paper_learning_rate =
      r.number_or("paper_learning_rate", anpc.paper_learning_rate, 1e-12, kBig);
  anpc.apply = choose(
      r, "apply", anpc.apply,
      {std::pair{"first", control::ApplyRule::First}, std::pair{"last", control::ApplyRule::Last}});
  anpc.time_budget_us = r.number_or("time_budget_us", anpc.time_budget_us, 0.0, 1e9);
  anpc.warm_start = r.boolean("warm_start").value_or(anpc.warm_start);
  // The older spelling of optimizer: gauss-newton-reused-hessian.
  if (r.boolean("reuse_hessian").value_or(false) &&
      anpc.optimizer == control::Optimizer::GaussNewton) {
    anpc.optimizer = control::Optimizer::GaussNewtonReusedHessian;
  }
  if (r.has("kanayama")) {
    const io::YamlReader k = r.child("kanayama");
    k.allow_only({"k_x_per_s", "k_y_per_m2", "k_theta_per_m", "velocity_loop_gain"});
    kanayama.k_x_per_s = k.number_or("k_x_per_s", kanayama.k_x_per_s, 0.0, kBig);
    kanayama.k_y_per_m2 = k.number_or("k_y_per_m2", kanayama.k_y_per_m2, 0.0, kBig);
    kanayama.k_theta_per_m = k.number_or("k_theta_per_m", kanayama.k_theta_per_m, 0.0, kBig);
    kanayama.velocity_loop_gain =
        k.number_or("velocity_loop_gain", kanayama.velocity_loop_gain, 1e-6, 1.0);
  }
  if (r.has("linear_mpc")) {
    const io::YamlReader m = r.child("linear_mpc");
    m.allow_only({"model", "horizon", "pose_weight", "velocity_weight", "input_weight",
                  "velocity_loop_gain"});
    const auto model =
        choose(m, "model", linear_mpc.model,
               {std::pair{"kinematic", control::MpcModel::Kinematic},
                std::pair{"velocity-augmented", control::MpcModel::VelocityAugmented}});
    if (model != linear_mpc.model && model == control::MpcModel::Kinematic) {
      linear_mpc = control::LinearMpcSettings::kinematic();
    }
    linear_mpc.model = model;
    linear_mpc.horizon =
        static_cast<int>(m.integer("horizon", 1, 100).value_or(linear_mpc.horizon));
    if (auto w = m.numbers("pose_weight", 3)) linear_mpc.pose_weight = {(*w)[0], (*w)[1], (*w)[2]};
    if (auto w = m.numbers("velocity_weight", 2)) linear_mpc.velocity_weight = {(*w)[0], (*w)[1]};
    if (auto w = m.numbers("input_weight", 2)) {
      if ((*w)[0] <= 0 || (*w)[1] <= 0) throw m.error("input_weight", "expected two numbers > 0");
      linear_mpc.input_weight = {(*w)[0], (*w)[1]};
    }
    linear_mpc.velocity_loop_gain =
        m.number_or("velocity_loop_gain", linear_mpc.velocity_loop_gain, 1e-6, 1.0);
  }
}

void ControllerSpec::set_motion(const control::MotionLimits& limits) {
  anpc.motion = kanayama.motion = linear_mpc.motion = limits;
}

void ControllerSpec::apply_scenario(const sim::Scenario& s) {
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

ControllerSpec controller_spec_from(const std::string& scenario_name_or_file) {
  ControllerSpec spec = default_controller_spec();
  if (scenario_name_or_file.empty() || scenario_name_or_file == "lemniscate" ||
      scenario_name_or_file == "square") {
    return spec;
  }
  const io::YamlReader root = io::YamlReader::load_file(scenario_name_or_file);
  if (root.has("controller")) spec.read(root.child("controller"));
  return spec;
}

ControllerBundle build_controller(const ControllerSpec& spec,
                                  std::unique_ptr<control::Predictor> neural,
                                  std::unique_ptr<control::Feedforward> neural_ff) {
  ControllerBundle b;
  switch (spec.kind) {
    case ControllerKind::Kanayama:
      b.controller = std::make_unique<control::Kanayama>(spec.kanayama);
      return b;
    case ControllerKind::LinearMpc:
      b.controller = std::make_unique<control::LinearMpc>(spec.linear_mpc);
      return b;
    case ControllerKind::Anpc:
      break;
  }
  // The nominal model is the *default* plant parameters: what a user believes the robot is.
  const plant::Parameters& nominal = spec.nominal;
  if (spec.predictor == PredictorKind::Neural) {
    if (!neural) throw std::logic_error("the neural predictor was not provided");
    b.predictor = std::move(neural);
  } else {
    b.predictor = std::make_unique<control::NominalPredictor>(
        control::NominalPredictor::Settings{nominal, spec.anpc.sample_time_s, 2});
  }
  switch (spec.feedforward) {
    case FeedforwardKind::Neural:
      if (!neural_ff) throw std::logic_error("the neural feedforward was not provided");
      b.feedforward = std::move(neural_ff);
      break;
    case FeedforwardKind::ModelInverse:
      b.feedforward =
          std::make_unique<control::ModelInverseFeedforward>(nominal, spec.anpc.sample_time_s);
      break;
    case FeedforwardKind::None:
      b.feedforward = std::make_unique<control::ZeroFeedforward>();
      break;
  }
  b.controller =
      std::make_unique<control::PredictiveController>(spec.anpc, *b.predictor, *b.feedforward);
  return b;
}

}  // namespace anpc::cli
