#pragma once
// The controller of a command: the library's recipe::ControllerSpec, from a scenario's
// `controller:` section over the tuned preset (recipe::tuned_controller).

#include <string>

#include "anpc/recipe/controller_spec.hpp"
#include "anpc/recipe/run.hpp"

namespace anpc::tool {

using recipe::ControllerKind;
using recipe::ControllerSpec;
using recipe::FeedforwardKind;
using recipe::PredictorKind;
using recipe::TrainedModels;

/// The `controller:` section of a scenario file over recipe::tuned_controller(); a built-in
/// scenario name or a file without the section gives the preset. Throws io::InputError.
[[nodiscard]] ControllerSpec controller_spec_from(const std::string& scenario_name_or_file);

}  // namespace anpc::tool
