#include "io/controller_yaml.hpp"

#include "anpc/recipe/options.hpp"
#include "io/option_table.hpp"

namespace anpc::io {

void read_controller(const YamlReader& r, recipe::ControllerSpec& spec) {
  std::vector<std::string> keys{"kanayama", "linear_mpc", "nominal_model"};
  recipe::for_each_controller_table(spec, [&](auto table, auto&) {
    for (const auto& o : table) keys.emplace_back(o.key);
  });
  r.allow_only(keys);
  recipe::for_each_controller_table(spec,
                                    [&](auto table, auto& part) { read_options(r, table, part); });
  if (r.has("kanayama")) {
    const YamlReader k = r.child("kanayama");
    k.allow_only(option_keys(recipe::kanayama_options()));
    read_options(k, recipe::kanayama_options(), spec.kanayama);
  }
  if (r.has("linear_mpc")) {
    const YamlReader m = r.child("linear_mpc");
    m.allow_only(option_keys(recipe::linear_mpc_options()));
    read_options(m, recipe::linear_mpc_options(), spec.linear_mpc);
  }
  if (r.has("nominal_model")) {
    const YamlReader n = r.child("nominal_model");
    n.allow_only(option_keys(recipe::nominal_model_options()));
    plant::Parameters given = spec.nominal_model.value_or(plant::Parameters{});
    read_options(n, recipe::nominal_model_options(), given);
    spec.nominal_model = given;
  }
}

nlohmann::json controller_to_json(const recipe::ControllerSpec& spec) {
  nlohmann::json j = nlohmann::json::object();
  recipe::for_each_controller_table(
      spec, [&](auto table, const auto& part) { j.update(options_to_json(table, part)); });
  j["kanayama"] = options_to_json(recipe::kanayama_options(), spec.kanayama);
  j["linear_mpc"] = options_to_json(recipe::linear_mpc_options(), spec.linear_mpc);
  // Written when the scenario gave it: otherwise the scenario's own nominal model applies.
  if (spec.nominal_model) {
    j["nominal_model"] = options_to_json(recipe::nominal_model_options(), *spec.nominal_model);
  }
  return j;
}

}  // namespace anpc::io
