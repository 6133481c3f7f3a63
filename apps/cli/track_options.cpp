#include "cli/track_options.hpp"

#include "anpc/recipe/options.hpp"

namespace anpc::cli {

void ControllerOptions::add_to(CLI::App& app, std::initializer_list<const char*> skip,
                               bool with_model_files) {
  flags.add_to(app, recipe::controller_options(), skip);
  anpc_flags.add_to(app, recipe::predictive_options(), skip);
  motion_flags.add_to(app, recipe::motion_limit_options(), skip);
  adaptation_flags.add_to(app, recipe::adaptation_options(), skip);
  if (!with_model_files) return;
  app.add_option("--model", model,
                 "identifier model file (model.json of anpc identify, identifier.json of track)")
      ->check(CLI::ExistingFile);
  app.add_option("--feedforward-model", feedforward_model,
                 "feedforward model file (feedforward.json of anpc track)")
      ->check(CLI::ExistingFile);
}

}  // namespace anpc::cli
