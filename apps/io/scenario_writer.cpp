// The scenario writer: a resolved scenario as JSON (run.json's record) and as the YAML file
// `anpc track --scenario` reads back (scenario.yaml of every run), in the reader's keys.
#include "io/scenario_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <limits>

#include "anpc/recipe/scenario_options.hpp"
#include "io/option_table.hpp"

namespace anpc::io {

namespace {
nlohmann::json to_json(const plant::Parameters& p) {
  return options_to_json(recipe::robot_parameter_options(), p);
}

nlohmann::json to_json(const std::vector<plant::DisturbanceTerm>& terms) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& t : terms) {
    const char* kind = t.kind == plant::DisturbanceTerm::Kind::Constant ? "constant"
                       : t.kind == plant::DisturbanceTerm::Kind::Step   ? "step"
                                                                        : "sine";
    nlohmann::json term = options_to_json(recipe::disturbance_term_options(), t);
    term["kind"] = kind;
    out.push_back(term);
  }
  return out;
}

void emit(YAML::Emitter& out, const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::object:
      out << YAML::BeginMap;
      for (const auto& [key, value] : j.items()) {
        if (value.is_null()) continue;
        out << YAML::Key << key << YAML::Value;
        emit(out, value);
      }
      out << YAML::EndMap;
      break;
    case nlohmann::json::value_t::array: {
      const bool numbers =
          std::all_of(j.begin(), j.end(), [](const auto& v) { return v.is_number(); });
      if (numbers) out << YAML::Flow;
      out << YAML::BeginSeq;
      for (const auto& v : j) emit(out, v);
      out << YAML::EndSeq;
      break;
    }
    case nlohmann::json::value_t::number_float:
      out << j.get<double>();
      break;
    case nlohmann::json::value_t::number_integer:
      out << j.get<std::int64_t>();
      break;
    case nlohmann::json::value_t::number_unsigned:
      out << j.get<std::uint64_t>();
      break;
    case nlohmann::json::value_t::boolean:
      out << j.get<bool>();
      break;
    case nlohmann::json::value_t::string:
      out << YAML::DoubleQuoted << j.get<std::string>();
      break;
    default:
      out << YAML::Null;
      break;
  }
}
}  // namespace

std::string to_yaml(const nlohmann::json& j) {
  YAML::Emitter out;
  out.SetDoublePrecision(std::numeric_limits<double>::max_digits10);
  out.SetBoolFormat(YAML::TrueFalseBool);
  out.SetBoolFormat(YAML::LowerCase);
  emit(out, j);
  return std::string(out.c_str()) + "\n";
}

std::string scenario_yaml(const sim::Scenario& s, const nlohmann::json& controller) {
  nlohmann::json j = to_json(s);
  if (s.trajectory.kind == sim::TrajectorySpec::Kind::File) {
    j["trajectory"]["file"] =
        std::filesystem::absolute(s.trajectory.file).lexically_normal().string();
  }
  if (!controller.is_null()) j["controller"] = controller;
  return "# The resolved scenario of this run: `anpc track --scenario` of this file repeats it.\n" +
         to_yaml(j);
}

nlohmann::json to_json(const sim::Scenario& s) {
  nlohmann::json j = options_to_json(recipe::scenario_options(), s);
  j["name"] = s.name;
  j["duration_s"] = s.duration_s ? nlohmann::json(*s.duration_s) : nlohmann::json(nullptr);
  j["seed"] = s.seed;
  nlohmann::json t;
  t["kind"] = std::string(sim::to_string(s.trajectory.kind));
  switch (s.trajectory.kind) {
    case sim::TrajectorySpec::Kind::Lemniscate:
      t.update(options_to_json(recipe::lemniscate_options(), s.trajectory.lemniscate));
      break;
    case sim::TrajectorySpec::Kind::Square:
      t.update(options_to_json(recipe::square_options(), s.trajectory.square));
      break;
    case sim::TrajectorySpec::Kind::Circle:
      t.update(options_to_json(recipe::circle_options(), s.trajectory.circle));
      break;
    case sim::TrajectorySpec::Kind::Line:
      t.update(options_to_json(recipe::line_options(), s.trajectory.line));
      break;
    case sim::TrajectorySpec::Kind::File:
      t["file"] = s.trajectory.file;
      break;
  }
  j["trajectory"] = t;
  j["initial_pose"] =
      s.initial_pose
          ? nlohmann::json({s.initial_pose->x(), s.initial_pose->y(), s.initial_pose->z()})
          : nlohmann::json(nullptr);
  if (s.engine.engine == plant::Engine::Mujoco) {
    const plant::MujocoSettings& m = s.engine.mujoco;
    j["plant"] = {{"engine", "mujoco"},
                  {"model", std::filesystem::absolute(m.model_file).lexically_normal().string()},
                  {"body", m.body},
                  {"right_joint", m.right_joint},
                  {"left_joint", m.left_joint}};
  } else {
    j["plant"] = to_json(s.robot.parameters);
    j["plant"].update(options_to_json(recipe::robot_options(), s.robot));
    // A plant of one's own is named, so that its record is not read as the catalogue robot's.
    if (s.engine.engine == plant::Engine::Custom) j["plant"]["engine"] = "custom";
  }
  // The drivetrain only when there is one, so that a record of the catalogue plant without a
  // drivetrain has no drivetrain keys.
  if (const plant::Drivetrain& d = s.robot.drivetrain;
      !d.ideal() && s.engine.engine == plant::Engine::Catalogue) {
    nlohmann::json& p = j["plant"];
    p.update(options_to_json(recipe::drivetrain_options(), s.robot));
    p["viscous_friction_Nms"] = {d.right.viscous_Nms, d.left.viscous_Nms};
    p["coulomb_friction_Nm"] = {d.right.coulomb_Nm, d.left.coulomb_Nm};
    if (d.wheel_radius_right_m) p["wheel_radius_right_m"] = *d.wheel_radius_right_m;
    if (d.wheel_radius_left_m) p["wheel_radius_left_m"] = *d.wheel_radius_left_m;
  }
  j["disturbance"] = {{"linear", to_json(s.robot.disturbance.linear)},
                      {"angular", to_json(s.robot.disturbance.angular)}};
  j["torque_limits"] = options_to_json(recipe::torque_limit_options(), s.robot.limits);
  j["sensor"] = options_to_json(recipe::sensor_options(), s.sensor);
  if (s.sensor.encoders.enabled) {
    j["sensor"]["encoders"] = options_to_json(recipe::encoder_options(), s.sensor.encoders);
  }
  j["estimator"] = options_to_json(recipe::estimator_options(), s.estimator);
  j["estimator"]["kind"] =
      s.estimator_kind ? std::string(estimation::to_string(*s.estimator_kind)) : "auto";
  j["events"] = nlohmann::json::array();
  for (const auto& e : s.robot.events) {
    nlohmann::json ej = to_json(e.parameters);
    ej["time_s"] = e.time_s;
    j["events"].push_back(ej);
  }
  j["excitation"] = options_to_json(recipe::excitation_options(), s.excitation);
  return j;
}

}  // namespace anpc::io
