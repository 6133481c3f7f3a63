#pragma once
// The controller flags shared by `track`, `compare` and `sweep`.

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "cli/controller_spec.hpp"

namespace anpc::cli {

struct ControllerOptions {
  std::optional<std::string> controller, predictor, feedforward, optimizer, apply;
  std::optional<int> horizon, tail_steps, max_iterations;
  std::optional<double> q, q_theta, r, r_rate, q_v, q_omega, max_speed, max_reverse_speed,
      max_angular_speed, time_budget_us, forgetting, initial_covariance;
  std::optional<bool> adapt, adapt_feedforward;
  std::string model;              ///< identifier model file (model.json of anpc identify)
  std::string feedforward_model;  ///< feedforward model file (feedforward.json of anpc track)

  void add_to(CLI::App& app, bool with_controller_kind);
  /// The scenario's controller section with these flags on top.
  void apply_to(ControllerSpec& spec) const;
};

}  // namespace anpc::cli
