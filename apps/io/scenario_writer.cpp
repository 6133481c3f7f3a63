// The scenario writer: a resolved scenario as JSON (run.json's record) and as the YAML file
// `anpc track --scenario` reads back (scenario.yaml of every run), in the reader's keys.
#include "io/scenario_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <limits>

namespace anpc::io {

namespace {
nlohmann::json to_json(const plant::Parameters& p) {
  return {{"mass_kg", p.mass_kg},
          {"inertia_kgm2", p.inertia_kgm2},
          {"axle_length_m", p.axle_length_m},
          {"wheel_radius_m", p.wheel_radius_m}};
}

nlohmann::json to_json(const std::vector<plant::DisturbanceTerm>& terms) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& t : terms) {
    const char* kind = t.kind == plant::DisturbanceTerm::Kind::Constant ? "constant"
                       : t.kind == plant::DisturbanceTerm::Kind::Step   ? "step"
                                                                        : "sine";
    out.push_back({{"kind", kind},
                   {"amplitude", t.amplitude},
                   {"frequency_radps", t.frequency_radps},
                   {"phase_rad", t.phase_rad},
                   {"start_s", t.start_s}});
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
  nlohmann::json j;
  j["name"] = s.name;
  j["sample_time_s"] = s.sample_time_s;
  j["duration_s"] = s.duration_s ? nlohmann::json(*s.duration_s) : nlohmann::json(nullptr);
  j["transient_s"] = s.transient_s;
  j["lost_position_error_m"] = s.lost_position_error_m;
  j["seed"] = s.seed;
  nlohmann::json t;
  t["kind"] = std::string(sim::to_string(s.trajectory.kind));
  switch (s.trajectory.kind) {
    case sim::TrajectorySpec::Kind::Lemniscate: {
      const auto& l = s.trajectory.lemniscate;
      t.update({{"center_x_m", l.center_x_m},
                {"center_y_m", l.center_y_m},
                {"amplitude_x_m", l.amplitude_x_m},
                {"amplitude_y_m", l.amplitude_y_m},
                {"period_s", l.period_s}});
      break;
    }
    case sim::TrajectorySpec::Kind::Square: {
      const auto& q = s.trajectory.square;
      t.update({{"origin_x_m", q.origin_x_m},
                {"origin_y_m", q.origin_y_m},
                {"side_m", q.side_m},
                {"speed_mps", q.speed_mps}});
      break;
    }
    case sim::TrajectorySpec::Kind::Circle: {
      const auto& c = s.trajectory.circle;
      t.update({{"center_x_m", c.center_x_m},
                {"center_y_m", c.center_y_m},
                {"radius_m", c.radius_m},
                {"period_s", c.period_s},
                {"phase_rad", c.phase_rad}});
      break;
    }
    case sim::TrajectorySpec::Kind::Line: {
      const auto& l = s.trajectory.line;
      t.update({{"start_x_m", l.start_x_m},
                {"start_y_m", l.start_y_m},
                {"heading_rad", l.heading_rad},
                {"speed_mps", l.speed_mps},
                {"length_m", l.length_m}});
      break;
    }
    case sim::TrajectorySpec::Kind::File:
      t["file"] = s.trajectory.file;
      break;
  }
  j["trajectory"] = t;
  j["initial_pose"] =
      s.initial_pose
          ? nlohmann::json({s.initial_pose->x(), s.initial_pose->y(), s.initial_pose->z()})
          : nlohmann::json(nullptr);
  j["slip_threshold_mps"] = s.slip_threshold_mps;
  if (s.engine.engine == plant::Engine::Mujoco) {
    const plant::MujocoSettings& m = s.engine.mujoco;
    j["plant"] = {{"engine", "mujoco"},
                  {"model", std::filesystem::absolute(m.model_file).lexically_normal().string()},
                  {"body", m.body},
                  {"right_joint", m.right_joint},
                  {"left_joint", m.left_joint}};
  } else {
    j["plant"] = to_json(s.robot.parameters);
    j["plant"]["panels_per_sample"] = s.robot.panels_per_sample;
    // A plant of one's own is named, so that its record is not read as the catalogue robot's.
    if (s.engine.engine == plant::Engine::Custom) j["plant"]["engine"] = "custom";
  }
  // The drivetrain only when there is one, so that a record of the catalogue plant without a
  // drivetrain has no drivetrain keys.
  if (const plant::Drivetrain& d = s.robot.drivetrain;
      !d.ideal() && s.engine.engine == plant::Engine::Catalogue) {
    nlohmann::json& p = j["plant"];
    p["viscous_friction_Nms"] = {d.right.viscous_Nms, d.left.viscous_Nms};
    p["coulomb_friction_Nm"] = {d.right.coulomb_Nm, d.left.coulomb_Nm};
    p["actuator_time_constant_s"] = d.actuator_time_constant_s;
    if (d.wheel_radius_right_m) p["wheel_radius_right_m"] = *d.wheel_radius_right_m;
    if (d.wheel_radius_left_m) p["wheel_radius_left_m"] = *d.wheel_radius_left_m;
    p["rk4_steps_per_panel"] = s.robot.rk4_steps_per_panel;
  }
  j["disturbance"] = {{"linear", to_json(s.robot.disturbance.linear)},
                      {"angular", to_json(s.robot.disturbance.angular)}};
  j["torque_limits"] = {{"right_Nm", s.robot.limits.max_abs_right_Nm},
                        {"left_Nm", s.robot.limits.max_abs_left_Nm}};
  j["sensor"] = {{"noise_std_position_m", s.sensor.noise_std_position_m},
                 {"noise_std_heading_rad", s.sensor.noise_std_heading_rad},
                 {"delay_samples", s.sensor.delay_samples},
                 {"dropout_probability", s.sensor.dropout_probability}};
  if (s.sensor.encoders.enabled) {
    j["sensor"]["encoders"] = {{"noise_std_radps", s.sensor.encoders.noise_std_radps},
                               {"counts_per_revolution", s.sensor.encoders.counts_per_revolution}};
  }
  const estimation::EstimatorSettings& f = s.estimator;
  j["estimator"] = {
      {"kind", s.estimator_kind ? std::string(estimation::to_string(*s.estimator_kind)) : "auto"},
      {"use_encoders", f.use_encoders},
      {"process_linear_acceleration_std_mps2", f.process_linear_acceleration_std_mps2},
      {"process_angular_acceleration_std_radps2", f.process_angular_acceleration_std_radps2},
      {"process_position_std_m", f.process_position_std_m},
      {"process_heading_std_rad", f.process_heading_std_rad},
      {"initial_position_std_m", f.initial_position_std_m},
      {"initial_heading_std_rad", f.initial_heading_std_rad}};
  j["events"] = nlohmann::json::array();
  for (const auto& e : s.robot.events) {
    nlohmann::json ej = to_json(e.parameters);
    ej["time_s"] = e.time_s;
    j["events"].push_back(ej);
  }
  const auto& x = s.excitation;
  j["excitation"] = {{"sample_time_s", x.sample_time_s},
                     {"amplitude_Nm", {x.amplitude_Nm.x(), x.amplitude_Nm.y()}},
                     {"offset_Nm", {x.offset_Nm.x(), x.offset_Nm.y()}},
                     {"switch_probability", x.switch_probability},
                     {"min_hold_samples", x.min_hold_samples}};
  return j;
}

}  // namespace anpc::io
