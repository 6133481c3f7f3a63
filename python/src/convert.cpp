#include "convert.hpp"

#include <cstdint>

#include "io/controller_yaml.hpp"
#include "io/error.hpp"
#include "io/number_text.hpp"
#include "io/scenario_yaml.hpp"
#include "python_plant.hpp"
#include "tool/controller_spec.hpp"

namespace anpc::python {

// ---- JSON <-> Python ------------------------------------------------------------------------

py::object to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (const auto& [key, value] : j.items()) d[py::str(key)] = to_python(value);
      return d;
    }
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& v : j) l.append(to_python(v));
      return l;
    }
    case nlohmann::json::value_t::number_float:
      return py::float_(j.get<double>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::string:
      return py::str(j.get<std::string>());
    default:
      return py::none();
  }
}

nlohmann::json from_python(const py::handle& o, const std::string& what) {
  if (o.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(o)) return o.cast<bool>();
  if (py::isinstance<py::int_>(o)) return o.cast<std::int64_t>();
  if (py::isinstance<py::float_>(o)) return o.cast<double>();
  if (py::isinstance<py::str>(o)) return o.cast<std::string>();
  if (py::isinstance<py::dict>(o)) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [key, value] : o.cast<py::dict>()) {
      const std::string k = py::str(key);
      j[k] = from_python(value, what.empty() ? k : what + "." + k);
    }
    return j;
  }
  if (py::isinstance<py::sequence>(o) || py::isinstance<py::array>(o)) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& v : py::iter(o)) j.push_back(from_python(v, what));
    return j;
  }
  if (py::hasattr(o, "__float__")) return o.cast<double>();  // numpy scalars
  throw py::type_error("key '" + what + "': expected a number, a string, a bool, a list or a " +
                       "dict, got " + std::string(py::str(o.get_type())));
}

YAML::Node yaml_node(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::object: {
      YAML::Node node(YAML::NodeType::Map);
      for (const auto& [key, value] : j.items()) {
        if (!value.is_null()) node[key] = yaml_node(value);
      }
      return node;
    }
    case nlohmann::json::value_t::array: {
      YAML::Node node(YAML::NodeType::Sequence);
      for (const auto& v : j) node.push_back(yaml_node(v));
      return node;
    }
    case nlohmann::json::value_t::number_float: {
      const double v = j.get<double>();
      if (std::isnan(v)) return YAML::Node(".nan");
      if (std::isinf(v)) return YAML::Node(v > 0 ? ".inf" : "-.inf");
      return YAML::Node(io::number_text(v));
    }
    case nlohmann::json::value_t::boolean:
      return YAML::Node(j.get<bool>() ? "true" : "false");
    case nlohmann::json::value_t::string:
      return YAML::Node(j.get<std::string>());
    case nlohmann::json::value_t::null:
      return YAML::Node(YAML::NodeType::Null);
    default:  // the integers
      return YAML::Node(j.dump());
  }
}

io::YamlReader yaml_reader(const nlohmann::json& mapping, const std::string& source) {
  return io::YamlReader(yaml_node(mapping), source, "");
}

// ---- Scenario --------------------------------------------------------------------------------

Scenario scenario_from(const std::string& name_or_path) {
  return {io::scenario_by_name_or_file(name_or_path), tool::controller_spec_from(name_or_path)};
}

Scenario scenario_from_dict(const py::dict& d) {
  const nlohmann::json j = from_python(d, "");
  const io::YamlReader r = yaml_reader(j, "scenario dict");
  Scenario s{io::read_scenario(r, "scenario", sim::paper_lemniscate())};
  if (r.has("controller")) io::read_controller(r.child("controller"), s.controller);
  return s;
}

nlohmann::json scenario_json(const Scenario& s) {
  nlohmann::json j = io::to_json(s.scenario);
  j["controller"] = io::controller_to_json(s.controller);
  return j;
}

Scenario as_scenario(const py::object& o) {
  if (py::isinstance<py::str>(o)) return scenario_from(o.cast<std::string>());
  return o.cast<Scenario>();
}

void set_seed(Scenario& scenario, const py::object& seed) {
  if (seed.is_none()) return;
  const auto s = seed.cast<std::int64_t>();
  if (s < 0) throw py::value_error("seed: expected an integer >= 0, got " + std::to_string(s));
  scenario.scenario.seed = static_cast<std::uint64_t>(s);
}

void use_plant(Scenario& scenario, const py::object& plant) {
  if (!plant.is_none()) scenario.scenario.engine = python_engine(plant);
}

recipe::ControllerSpec controller_over(recipe::ControllerSpec base, const py::object& controller,
                                       const py::object& horizon, const py::dict& options,
                                       const std::string& source) {
  nlohmann::json j = from_python(options, "");
  if (!controller.is_none()) j["kind"] = from_python(controller, "controller");
  if (!horizon.is_none()) j["horizon"] = from_python(horizon, "horizon");
  if (!j.empty()) io::read_controller(yaml_reader(j, source), base);
  return base;
}

// ---- Models ----------------------------------------------------------------------------------

recipe::TrainedModels models_of(const py::object& identifier, const py::object& feedforward) {
  recipe::TrainedModels m;
  if (!identifier.is_none()) m.identifier = identifier.cast<ident::IdentifierModel>();
  if (!feedforward.is_none()) m.feedforward = feedforward.cast<control::FeedforwardModel>();
  return m;
}

}  // namespace anpc::python
