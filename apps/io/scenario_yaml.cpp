#include "io/scenario_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "io/builtin_files.hpp"
#include "io/yaml_reader.hpp"

namespace anpc::io {

namespace {

const std::vector<ScenarioSection> kSections{
    {"disturbance term", {"kind", "amplitude", "frequency_radps", "phase_rad", "start_s"}},
    {"top level",
     {"name", "sample_time_s", "duration_s", "transient_s", "lost_position_error_m",
      "slip_threshold_mps", "seed", "trajectory", "initial_pose", "plant", "disturbance",
      "torque_limits", "sensor", "events", "excitation", "estimator", "controller"}},
    {"plant",
     {"engine", "model", "body", "right_joint", "left_joint", "mass_kg", "inertia_kgm2",
      "axle_length_m", "wheel_radius_m", "panels_per_sample", "viscous_friction_Nms",
      "coulomb_friction_Nm", "actuator_time_constant_s", "wheel_radius_right_m",
      "wheel_radius_left_m", "rk4_steps_per_panel"}},
    {"torque_limits", {"right_Nm", "left_Nm"}},
    {"sensor",
     {"noise_std_position_m", "noise_std_heading_rad", "delay_samples", "dropout_probability",
      "encoders"}},
    {"sensor.encoders", {"noise_std_radps", "counts_per_revolution"}},
    {"estimator",
     {"kind", "use_encoders", "process_linear_acceleration_std_mps2",
      "process_angular_acceleration_std_radps2", "process_position_std_m",
      "process_heading_std_rad", "initial_position_std_m", "initial_heading_std_rad"}},
    {"events", {"time_s", "mass_kg", "inertia_kgm2", "axle_length_m", "wheel_radius_m"}},
    {"excitation",
     {"sample_time_s", "amplitude_Nm", "offset_Nm", "switch_probability", "min_hold_samples"}},
};

const std::vector<std::string>& keys_of(const std::string& section) {
  for (const auto& s : kSections) {
    if (s.name == section) return s.keys;
  }
  throw std::logic_error("no scenario section " + section);
}

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kBig = 1e9;

void read_parameters(const YamlReader& r, plant::Parameters& p) {
  p.mass_kg = r.number_or("mass_kg", p.mass_kg, 1e-6, kBig);
  p.inertia_kgm2 = r.number_or("inertia_kgm2", p.inertia_kgm2, 1e-9, kBig);
  p.axle_length_m = r.number_or("axle_length_m", p.axle_length_m, 1e-6, kBig);
  p.wheel_radius_m = r.number_or("wheel_radius_m", p.wheel_radius_m, 1e-6, kBig);
}

// A (right, left) pair of numbers >= 0, e.g. each wheel's friction.
void read_wheel_pair(const YamlReader& r, const char* key, double& right, double& left) {
  if (const auto pair = r.numbers(key, 2)) {
    if ((*pair)[0] < 0.0 || (*pair)[1] < 0.0) {
      throw r.error(key, "expected two numbers >= 0 (right, left)");
    }
    right = (*pair)[0];
    left = (*pair)[1];
  }
}

// The plant's drivetrain (friction, motor lag, each wheel's radius) and its RK4 steps.
void read_drivetrain(const YamlReader& p, plant::Robot::Settings& robot) {
  plant::Drivetrain& d = robot.drivetrain;
  read_wheel_pair(p, "viscous_friction_Nms", d.right.viscous_Nms, d.left.viscous_Nms);
  read_wheel_pair(p, "coulomb_friction_Nm", d.right.coulomb_Nm, d.left.coulomb_Nm);
  d.actuator_time_constant_s =
      p.number_or("actuator_time_constant_s", d.actuator_time_constant_s, 0.0, 1e3);
  if (auto r = p.number("wheel_radius_right_m", 1e-6, kBig)) d.wheel_radius_right_m = *r;
  if (auto r = p.number("wheel_radius_left_m", 1e-6, kBig)) d.wheel_radius_left_m = *r;
  if (auto n = p.integer("rk4_steps_per_panel", 1, 10000)) {
    robot.rk4_steps_per_panel = static_cast<int>(*n);
  }
}

// The keys of the catalogue robot alone: a MuJoCo robot's come from its file.
constexpr std::array kCatalogueKeys{"mass_kg",
                                    "inertia_kgm2",
                                    "axle_length_m",
                                    "wheel_radius_m",
                                    "panels_per_sample",
                                    "viscous_friction_Nms",
                                    "coulomb_friction_Nm",
                                    "actuator_time_constant_s",
                                    "wheel_radius_right_m",
                                    "wheel_radius_left_m",
                                    "rk4_steps_per_panel"};

}  // namespace

// A whole text file; `what` names where its path came from.
std::string read_text_file(const std::string& path, const std::string& what) {
  // A robot file is a few kilobytes; a device or a huge file is a mistake, not a robot.
  constexpr std::uintmax_t kMaxBytes = 64u << 20;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw input_error(what, "", "'" + path + "' is a folder, expected an MJCF robot file");
  }
  if (!std::filesystem::exists(path, ec)) {
    throw input_error(what, "", "cannot read the robot file '" + path + "': no such file");
  }
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw input_error(what, "",
                      "'" + path + "' is not a regular file, expected an MJCF robot file");
  }
  if (std::filesystem::file_size(path, ec) > kMaxBytes) {
    throw input_error(what, "", "the robot file '" + path + "' is larger than 64 MiB");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw input_error(what, "", "cannot read the robot file '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

plant::MujocoSettings read_mujoco_robot(const std::string& path, const std::string& what) {
  plant::MujocoSettings m;
  m.model_file = std::filesystem::path(path).lexically_normal().string();
  m.model_xml = read_text_file(m.model_file, what);
  return m;
}

namespace {

// The robot file of a MuJoCo plant, relative to the scenario file, read whole.
plant::MujocoSettings read_mujoco(const YamlReader& p) {
  for (const char* key : kCatalogueKeys) {
    if (p.has(key)) {
      throw p.error(key, "is a key of the catalogue robot; a MuJoCo robot's physics is its file's");
    }
  }
  const auto model = p.string("model");
  if (!model || model->empty()) throw p.error("model", "expected the path of an MJCF robot file");
  const std::filesystem::path path(*model);
  const std::filesystem::path resolved =
      path.is_absolute() ? path : std::filesystem::path(p.file()).parent_path() / path;
  plant::MujocoSettings m = read_mujoco_robot(resolved.string(), p.file() + ": plant.model");
  m.body = p.string("body").value_or(m.body);
  m.right_joint = p.string("right_joint").value_or(m.right_joint);
  m.left_joint = p.string("left_joint").value_or(m.left_joint);
  return m;
}

void read_plant(const YamlReader& r, sim::Scenario& s) {
  const YamlReader p = r.child("plant");
  p.allow_only(keys_of("plant"));
  const std::string engine_name = p.string("engine").value_or("catalogue");
  const auto engine = plant::engine_from_string(engine_name);
  if (engine_name == "custom") {
    throw p.error("engine",
                  "custom is a plant of one's own code (EngineSettings::custom in C++, plant= in "
                  "Python), which a file cannot give: run it from that code");
  }
  if (!engine) throw p.error("engine", "expected catalogue or mujoco, got '" + engine_name + "'");
  if (*engine == plant::Engine::Mujoco) {
    try {
      sim::use_mujoco_robot(s, read_mujoco(p));
    } catch (const std::invalid_argument& e) {
      throw input_error(p.file(), "plant.model", e.what());
    }
    return;
  }
  for (const char* key : {"model", "body", "right_joint", "left_joint"}) {
    if (p.has(key)) throw p.error(key, "is a key of a MuJoCo robot (engine: mujoco)");
  }
  s.engine = {};
  read_parameters(p, s.robot.parameters);
  if (auto n = p.integer("panels_per_sample", 1, 10000)) {
    s.robot.panels_per_sample = static_cast<int>(*n);
  }
  read_drivetrain(p, s.robot);
}

plant::DisturbanceTerm read_term(const YamlReader& r) {
  r.allow_only(keys_of("disturbance term"));
  const auto kind = r.string("kind");
  if (!kind) throw r.error("kind", "expected one of: constant, step, sine");
  plant::DisturbanceTerm t;
  if (*kind == "constant") {
    t.kind = plant::DisturbanceTerm::Kind::Constant;
  } else if (*kind == "step") {
    t.kind = plant::DisturbanceTerm::Kind::Step;
  } else if (*kind == "sine") {
    t.kind = plant::DisturbanceTerm::Kind::Sine;
  } else {
    throw r.error("kind", "expected one of: constant, step, sine, got '" + *kind + "'");
  }
  t.amplitude = r.number_or("amplitude", 0.0, -kBig, kBig);
  t.frequency_radps = r.number_or("frequency_radps", 0.0, 0.0, kBig);
  t.phase_rad = r.number_or("phase_rad", 0.0, -kBig, kBig);
  t.start_s = r.number_or("start_s", 0.0, -kBig, kBig);
  return t;
}

plant::Disturbance read_disturbance(const YamlReader& root) {
  const YamlReader r = root.child("disturbance");
  if (r.is_scalar()) {
    const std::string name = r.scalar();
    if (name == "none") return plant::Disturbance::none();
    if (name == "paper") return plant::Disturbance::paper();
    throw root.error("disturbance",
                     "expected 'none', 'paper' or a mapping with linear/angular "
                     "term lists, got '" +
                         name + "'");
  }
  r.allow_only({"linear", "angular"});
  plant::Disturbance d;
  for (const char* channel : {"linear", "angular"}) {
    if (!r.has(channel)) continue;
    const YamlReader list = r.child(channel);
    if (!list.is_sequence()) throw r.error(channel, "expected a list of terms");
    auto& terms = std::string(channel) == "linear" ? d.linear : d.angular;
    for (std::size_t i = 0; i < list.size(); ++i) terms.push_back(read_term(list.element(i)));
  }
  return d;
}

void read_trajectory(const YamlReader& root, sim::TrajectorySpec& spec) {
  const YamlReader r = root.child("trajectory");
  if (r.is_scalar()) {
    const auto kind = sim::trajectory_kind_from_string(r.scalar());
    if (!kind || *kind == sim::TrajectorySpec::Kind::File) {
      throw root.error("trajectory",
                       "expected one of: lemniscate, square, circle, line, or a "
                       "mapping with kind: file and file: PATH");
    }
    spec.kind = *kind;
    return;
  }
  const auto kind_name = r.string("kind");
  if (!kind_name) throw r.error("kind", "expected one of: lemniscate, square, circle, line, file");
  const auto kind = sim::trajectory_kind_from_string(*kind_name);
  if (!kind) {
    throw r.error("kind", "expected one of: lemniscate, square, circle, line, file, got '" +
                              *kind_name + "'");
  }
  spec.kind = *kind;
  switch (*kind) {
    case sim::TrajectorySpec::Kind::Lemniscate: {
      r.allow_only(
          {"kind", "center_x_m", "center_y_m", "amplitude_x_m", "amplitude_y_m", "period_s"});
      auto& s = spec.lemniscate;
      s.center_x_m = r.number_or("center_x_m", s.center_x_m, -kBig, kBig);
      s.center_y_m = r.number_or("center_y_m", s.center_y_m, -kBig, kBig);
      s.amplitude_x_m = r.number_or("amplitude_x_m", s.amplitude_x_m, -kBig, kBig);
      s.amplitude_y_m = r.number_or("amplitude_y_m", s.amplitude_y_m, -kBig, kBig);
      s.period_s = r.number_or("period_s", s.period_s, 1e-3, kBig);
      break;
    }
    case sim::TrajectorySpec::Kind::Square: {
      r.allow_only({"kind", "origin_x_m", "origin_y_m", "side_m", "speed_mps"});
      auto& s = spec.square;
      s.origin_x_m = r.number_or("origin_x_m", s.origin_x_m, -kBig, kBig);
      s.origin_y_m = r.number_or("origin_y_m", s.origin_y_m, -kBig, kBig);
      s.side_m = r.number_or("side_m", s.side_m, 1e-6, kBig);
      s.speed_mps = r.number_or("speed_mps", s.speed_mps, 1e-6, kBig);
      break;
    }
    case sim::TrajectorySpec::Kind::Circle: {
      r.allow_only({"kind", "center_x_m", "center_y_m", "radius_m", "period_s", "phase_rad"});
      auto& s = spec.circle;
      s.center_x_m = r.number_or("center_x_m", s.center_x_m, -kBig, kBig);
      s.center_y_m = r.number_or("center_y_m", s.center_y_m, -kBig, kBig);
      s.radius_m = r.number_or("radius_m", s.radius_m, 1e-6, kBig);
      s.period_s = r.number_or("period_s", s.period_s, 1e-3, kBig);
      s.phase_rad = r.number_or("phase_rad", s.phase_rad, -kBig, kBig);
      break;
    }
    case sim::TrajectorySpec::Kind::Line: {
      r.allow_only({"kind", "start_x_m", "start_y_m", "heading_rad", "speed_mps", "length_m"});
      auto& s = spec.line;
      s.start_x_m = r.number_or("start_x_m", s.start_x_m, -kBig, kBig);
      s.start_y_m = r.number_or("start_y_m", s.start_y_m, -kBig, kBig);
      s.heading_rad = r.number_or("heading_rad", s.heading_rad, -kBig, kBig);
      s.speed_mps = r.number_or("speed_mps", s.speed_mps, 1e-6, kBig);
      s.length_m = r.number_or("length_m", s.length_m, 1e-6, kBig);
      break;
    }
    case sim::TrajectorySpec::Kind::File: {
      r.allow_only({"kind", "file"});
      const auto file = r.string("file");
      if (!file || file->empty()) throw r.error("file", "expected the path of a CSV file");
      // Relative paths are relative to the scenario file.
      const std::filesystem::path p(*file);
      spec.file = p.is_absolute() ? p.string()
                                  : (std::filesystem::path(root.file()).parent_path() / p).string();
      break;
    }
  }
}

}  // namespace

sim::Scenario load_scenario(const std::string& path, const sim::Scenario& base) {
  return read_scenario(YamlReader::load_file(path), std::filesystem::path(path).stem().string(),
                       base);
}

sim::Scenario read_scenario(const YamlReader& r, const std::string& name,
                            const sim::Scenario& base) {
  r.allow_only(keys_of("top level"));
  // `controller` is read by the commands that use it (cli::controller_spec_from).
  sim::Scenario s = base;
  s.name = r.string("name").value_or(name);
  s.sample_time_s =
      r.number_or("sample_time_s", s.sample_time_s, kSampleTimeRange.min, kSampleTimeRange.max);
  // Without duration_s, one lap of the file's own trajectory (sim::duration), not the base's.
  s.duration_s = r.number("duration_s", kDurationRange.min, kDurationRange.max);
  s.transient_s =
      r.number_or("transient_s", s.transient_s, kTransientRange.min, kTransientRange.max);
  s.lost_position_error_m = r.number_or("lost_position_error_m", s.lost_position_error_m, 1e-6,
                                        std::numeric_limits<double>::infinity());
  if (auto seed = r.integer("seed", 0, std::numeric_limits<std::int64_t>::max())) {
    s.seed = static_cast<std::uint64_t>(*seed);
  }
  if (r.has("trajectory")) {
    const auto previous = s.trajectory.kind;
    read_trajectory(r, s.trajectory);
    // The base's initial pose belongs to the base's trajectory.
    if (s.trajectory.kind != previous && !r.has("initial_pose")) s.initial_pose.reset();
  }
  if (auto q = r.numbers("initial_pose", 3)) s.initial_pose = Pose((*q)[0], (*q)[1], (*q)[2]);
  s.slip_threshold_mps = r.number_or("slip_threshold_mps", s.slip_threshold_mps, 1e-6, 1e3);
  if (r.has("plant")) read_plant(r, s);
  if (r.has("disturbance")) s.robot.disturbance = read_disturbance(r);
  if (r.has("torque_limits")) {
    const YamlReader l = r.child("torque_limits");
    l.allow_only(keys_of("torque_limits"));
    s.robot.limits.max_abs_right_Nm = l.number_or("right_Nm", kInf, 1e-9, kInf);
    s.robot.limits.max_abs_left_Nm = l.number_or("left_Nm", kInf, 1e-9, kInf);
  }
  if (r.has("sensor")) {
    const YamlReader n = r.child("sensor");
    n.allow_only(keys_of("sensor"));
    s.sensor.noise_std_position_m = n.number_or("noise_std_position_m", 0.0, 0.0, 100.0);
    s.sensor.noise_std_heading_rad = n.number_or("noise_std_heading_rad", 0.0, 0.0, 100.0);
    s.sensor.delay_samples = static_cast<int>(n.integer("delay_samples", 0, 1000).value_or(0));
    s.sensor.dropout_probability = n.number_or("dropout_probability", 0.0, 0.0, 0.99);
    s.sensor.encoders = {};
    if (n.has("encoders")) {
      const YamlReader e = n.child("encoders");
      e.allow_only(keys_of("sensor.encoders"));
      s.sensor.encoders.enabled = true;
      s.sensor.encoders.noise_std_radps = e.number_or("noise_std_radps", 0.0, 0.0, 1e3);
      s.sensor.encoders.counts_per_revolution =
          static_cast<int>(e.integer("counts_per_revolution", 0, 100000000).value_or(0));
    }
  }
  if (r.has("estimator")) {
    const YamlReader e = r.child("estimator");
    e.allow_only(keys_of("estimator"));
    if (const auto kind = e.string("kind")) {
      if (*kind == "auto") {
        s.estimator_kind.reset();
      } else if (const auto k = estimation::estimator_kind_from_string(*kind)) {
        s.estimator_kind = *k;
      } else {
        throw e.error("kind", "expected one of: auto, none, ekf, got '" + *kind + "'");
      }
    }
    auto& f = s.estimator;
    f.use_encoders = e.boolean("use_encoders").value_or(f.use_encoders);
    f.process_linear_acceleration_std_mps2 = e.number_or(
        "process_linear_acceleration_std_mps2", f.process_linear_acceleration_std_mps2, 0.0, 1e3);
    f.process_angular_acceleration_std_radps2 =
        e.number_or("process_angular_acceleration_std_radps2",
                    f.process_angular_acceleration_std_radps2, 0.0, 1e3);
    f.process_position_std_m =
        e.number_or("process_position_std_m", f.process_position_std_m, 0.0, 100.0);
    f.process_heading_std_rad =
        e.number_or("process_heading_std_rad", f.process_heading_std_rad, 0.0, 100.0);
    f.initial_position_std_m =
        e.number_or("initial_position_std_m", f.initial_position_std_m, 0.0, 100.0);
    f.initial_heading_std_rad =
        e.number_or("initial_heading_std_rad", f.initial_heading_std_rad, 0.0, 100.0);
  }
  if (r.has("events")) {
    const YamlReader list = r.child("events");
    if (!list.is_sequence()) throw r.error("events", "expected a list of parameter changes");
    s.robot.events.clear();
    plant::Parameters current = s.robot.parameters;
    double last_time = -kInf;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const YamlReader e = list.element(i);
      e.allow_only(keys_of("events"));
      const auto t = e.number("time_s", 0.0, 1e9);
      if (!t) throw e.error("time_s", "expected the time of the change [s]");
      if (*t < last_time) throw e.error("time_s", "expected events in time order");
      last_time = *t;
      read_parameters(e, current);  // a change keeps what it does not name
      s.robot.events.push_back({*t, current});
    }
  }
  if (r.has("excitation")) {
    const YamlReader x = r.child("excitation");
    x.allow_only(keys_of("excitation"));
    auto& e = s.excitation;
    e.sample_time_s = x.number_or("sample_time_s", e.sample_time_s, 1e-4, 1e4);
    if (auto a = x.numbers("amplitude_Nm", 2)) e.amplitude_Nm = Torques((*a)[0], (*a)[1]);
    if (auto o = x.numbers("offset_Nm", 2)) e.offset_Nm = Torques((*o)[0], (*o)[1]);
    if ((e.amplitude_Nm.array() < 0).any()) {
      throw x.error("amplitude_Nm", "expected two amplitudes >= 0");
    }
    e.switch_probability = x.number_or("switch_probability", e.switch_probability, 1e-6, 1.0);
    e.min_hold_samples =
        static_cast<int>(x.integer("min_hold_samples", 1, 1000000).value_or(e.min_hold_samples));
  }
  return s;
}

const std::vector<ScenarioSection>& scenario_sections() { return kSections; }

std::optional<std::string> scenario_file(const std::string& name_or_path) {
  if (name_or_path == "lemniscate" || name_or_path == "square") return std::nullopt;
  return builtin_or_file(name_or_path, "--scenario", "", {"lemniscate", "square"}).string();
}

sim::Scenario scenario_by_name_or_file(const std::string& name_or_path) {
  if (name_or_path == "lemniscate") return sim::paper_lemniscate();
  if (name_or_path == "square") return sim::paper_square();
  return load_scenario(*scenario_file(name_or_path));
}

}  // namespace anpc::io
