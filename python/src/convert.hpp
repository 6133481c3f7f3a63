#pragma once
// What the module's files share: JSON and YAML to and from Python objects, the scenario a
// function is given (a built-in name, a file, a dict or a Scenario) and the trained models.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <yaml-cpp/yaml.h>

#include <nlohmann/json.hpp>
#include <string>

#include "anpc/recipe/controller_spec.hpp"
#include "anpc/recipe/run.hpp"
#include "anpc/sim/scenario.hpp"
#include "io/yaml_reader.hpp"

namespace py = pybind11;

namespace anpc::python {

static_assert(sizeof(Pose) == 3 * sizeof(double), "a (n, 3) array is n poses");

/// A float64 array, C-contiguous (a list or another dtype is converted).
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// JSON as Python objects: dicts, lists, str, int, float, bool and None.
py::object to_python(const nlohmann::json& j);

/// Python objects as JSON; `what` names the value in the message of a type the scenario keys cannot
/// hold.
nlohmann::json from_python(const py::handle& o, const std::string& what);

/// JSON as the YAML node a file with the same content parses to: numbers to the last digit
/// (io::number_text), the infinities as .inf, null members left out as io::to_yaml leaves them.
/// Built, not parsed, so that its nodes have no line for a message to quote.
YAML::Node yaml_node(const nlohmann::json& j);

/// A mapping as the tool's YAML reader sees it, named `source` in messages: the same checks and
/// messages as a scenario file.
io::YamlReader yaml_reader(const nlohmann::json& mapping, const std::string& source);

/// A scenario with its `controller:` section, as a scenario file holds them.
struct Scenario {
  sim::Scenario scenario;
  recipe::ControllerSpec controller = recipe::tuned_controller();
};

/// A built-in scenario or a scenario file, with its controller section.
Scenario scenario_from(const std::string& name_or_path);

/// A scenario from a dict of the scenario file's keys, read with the file's checks.
Scenario scenario_from_dict(const py::dict& d);

/// The scenario and its controller section as the JSON of a scenario file.
nlohmann::json scenario_json(const Scenario& s);

/// Accepts a Scenario, a built-in name or a file path.
Scenario as_scenario(const py::object& o);

/// The scenario's seed from a `seed=` keyword (None: the scenario's own), checked as the tool's.
void set_seed(Scenario& scenario, const py::object& seed);

/// The scenario driving `plant` (an object of the plant protocol or a factory of one,
/// python_plant.hpp) in place of its own; None keeps its own.
void use_plant(Scenario& scenario, const py::object& plant);

/// The controller `controller` (a kind name), `horizon` and `options` (keys of the scenario's
/// `controller:` section) describe over `base`, read as that section is (named `source`).
recipe::ControllerSpec controller_over(recipe::ControllerSpec base, const py::object& controller,
                                       const py::object& horizon, const py::dict& options,
                                       const std::string& source);

/// The given networks (None: to be trained), as a run takes them.
recipe::TrainedModels models_of(const py::object& identifier, const py::object& feedforward);

/// The value of an optional as a Python object, or None.
py::object optional_object(const auto& value) { return value ? py::cast(*value) : py::none(); }

}  // namespace anpc::python
