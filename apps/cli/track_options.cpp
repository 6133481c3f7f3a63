#include "cli/track_options.hpp"

#include "cli/flag_checks.hpp"

namespace anpc::cli {

void ControllerOptions::add_to(CLI::App& app, bool with_controller_kind) {
  if (with_controller_kind) {
    app.add_option("--controller", controller, "anpc (default), kanayama or linear-mpc")
        ->check(CLI::IsMember({"anpc", "kanayama", "linear-mpc"}));
  }
  app.add_option("--horizon,-N", horizon, "prediction horizon N of the anpc controller")
      ->check(integer_in(1, 50));
  app.add_option("--tail", tail_steps, "samples judged past the horizon with tau' = 0")
      ->check(integer_in(0, 50));
  app.add_option("--optimizer", optimizer, "paper, gradient or gauss-newton")
      ->check(CLI::IsMember({"paper", "gradient", "gauss-newton"}));
  app.add_option("--predictor", predictor, "neural (the identifier) or nominal (true physics)")
      ->check(CLI::IsMember({"neural", "nominal"}));
  app.add_option("--feedforward", feedforward, "neural, model-inverse or none")
      ->check(CLI::IsMember({"neural", "model-inverse", "none"}));
  app.add_option("--adapt", adapt,
                 "online adaptation of the neural identifier (true/false; default false)");
  app.add_option("--adapt-feedforward", adapt_feedforward,
                 "online adaptation of the neural feedforward (true/false; default false)");
  app.add_option("--adapt-forgetting", forgetting,
                 "forgetting factor of the identifier's recursive least squares, in (0, 1]")
      ->check(number_in(1e-3, 1.0));
  app.add_option("--adapt-p0", initial_covariance,
                 "initial covariance of the recursive least squares (trust in the offline "
                 "weights: smaller is more trust)")
      ->check(number_in(1e-12, 1e6));
  app.add_option("--model", model,
                 "identifier model file (model.json of anpc identify, identifier.json of track)")
      ->check(CLI::ExistingFile);
  app.add_option("--feedforward-model", feedforward_model,
                 "feedforward model file (feedforward.json of anpc track)")
      ->check(CLI::ExistingFile);
  app.add_option("--q", q, "weight Q on the position errors [1/m^2]")->check(non_negative());
  app.add_option("--q-theta", q_theta, "weight on the orientation error [1/rad^2]")
      ->check(non_negative());
  app.add_option("--r", r, "weight R on the feedback torques [1/(N m)^2]")->check(non_negative());
  app.add_option("--r-rate", r_rate, "weight on the torque rate [1/(N m)^2] (not in the paper)")
      ->check(non_negative());
  app.add_option("--q-v", q_v,
                 "weight on each predicted sample's speed error (v_r - v)^2 [s^2/m^2] (not in the "
                 "paper)")
      ->check(non_negative());
  app.add_option("--q-omega", q_omega,
                 "weight on each predicted sample's (omega_r - omega)^2 [s^2/rad^2] (not in the "
                 "paper)")
      ->check(non_negative());
  app.add_option("--max-speed", max_speed,
                 "speed limit |v| of every controller [m/s] (inf: none; default 0.5)")
      ->check(positive_or_inf());
  app.add_option("--max-reverse-speed", max_reverse_speed,
                 "reverse speed limit -v of every controller [m/s] (inf: none; default 0, forward "
                 "only)")
      ->check(non_negative_or_inf());
  app.add_option("--max-angular-speed", max_angular_speed,
                 "angular speed limit |omega| of every controller [rad/s] (inf: none; default 2 "
                 "pi, a turn a second)")
      ->check(positive_or_inf());
  app.add_option("--apply", apply, "first (receding horizon) or last (literal eq. 75)")
      ->check(CLI::IsMember({"first", "last"}));
  app.add_option("--max-iterations", max_iterations, "optimiser iterations per step at most")
      ->check(integer_in(0, 10000));
  app.add_option("--time-budget-us", time_budget_us, "stop optimising after this long per step")
      ->check(non_negative());
}

void ControllerOptions::apply_to(ControllerSpec& spec) const {
  if (controller) {
    spec.kind = *controller == "kanayama"     ? ControllerKind::Kanayama
                : *controller == "linear-mpc" ? ControllerKind::LinearMpc
                                              : ControllerKind::Anpc;
  }
  if (predictor)
    spec.predictor = *predictor == "neural" ? PredictorKind::Neural : PredictorKind::Nominal;
  if (feedforward) {
    spec.feedforward = *feedforward == "neural"          ? FeedforwardKind::Neural
                       : *feedforward == "model-inverse" ? FeedforwardKind::ModelInverse
                                                         : FeedforwardKind::None;
  }
  if (optimizer) {
    spec.anpc.optimizer = *optimizer == "paper"      ? control::Optimizer::Paper
                          : *optimizer == "gradient" ? control::Optimizer::Gradient
                                                     : control::Optimizer::GaussNewton;
  }
  if (apply)
    spec.anpc.apply = *apply == "last" ? control::ApplyRule::Last : control::ApplyRule::First;
  if (adapt) spec.adaptation.enabled = *adapt;
  if (adapt_feedforward) spec.adapt_feedforward = *adapt_feedforward;
  if (forgetting) spec.adaptation.forgetting = *forgetting;
  if (initial_covariance) spec.adaptation.initial_covariance = *initial_covariance;
  if (horizon) spec.anpc.horizon = *horizon;
  if (tail_steps) spec.anpc.tail_steps = *tail_steps;
  if (max_iterations) spec.anpc.max_iterations = *max_iterations;
  if (q) spec.anpc.q = *q;
  if (q_theta) spec.anpc.q_theta = *q_theta;
  if (r) spec.anpc.r = *r;
  if (r_rate) spec.anpc.r_rate = *r_rate;
  if (q_v) spec.anpc.q_v = *q_v;
  if (q_omega) spec.anpc.q_omega = *q_omega;
  control::MotionLimits motion = spec.motion();
  if (max_speed) motion.max_speed_mps = *max_speed;
  if (max_reverse_speed) motion.max_reverse_speed_mps = *max_reverse_speed;
  if (max_angular_speed) motion.max_angular_speed_radps = *max_angular_speed;
  spec.set_motion(motion);
  if (time_budget_us) spec.anpc.time_budget_us = *time_budget_us;
}

}  // namespace anpc::cli
