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

#include "anpc/recipe/scenario_options.hpp"
#include "io/builtin_files.hpp"
#include "io/option_table.hpp"
#include "io/yaml_reader.hpp"

namespace anpc::io {

namespace {

// The keys of option tables followed by `by_hand`, the keys read and written by hand.
template <typename... Tables>
std::vector<std::string> keys(std::initializer_list<const char*> by_hand, const Tables&... tables) {
  std::vector<std::string> out;
  (
      [&] {
        for (const auto& o : tables) out.emplace_back(o.key);
      }(),
      ...);
  for (const char* k : by_hand) out.emplace_back(k);
  return out;
}

// The plant's keys of a MuJoCo robot; every other plant key but `engine` is the catalogue
// robot's (a MuJoCo robot's physics comes from its file).
constexpr std::array kMujocoKeys{"model", "body", "right_joint", "left_joint"};

const std::vector<ScenarioSection> kSections{
    {"disturbance term", keys({"kind"}, recipe::disturbance_term_options())},
    {"top level",
     keys({"name", "duration_s", "seed", "trajectory", "initial_pose", "plant", "disturbance",
           "torque_limits", "sensor", "events", "excitation", "estimator", "controller"},
          recipe::scenario_options())},
    {"plant",
     [] {
       std::vector<std::string> k = keys({"engine"}, recipe::robot_parameter_options(),
                                         recipe::robot_options(), recipe::drivetrain_options());
       k.insert(k.end(), kMujocoKeys.begin(), kMujocoKeys.end());
       // The catalogue robot's keys read by hand.
       for (const char* key : {"viscous_friction_Nms", "coulomb_friction_Nm",
                               "wheel_radius_right_m", "wheel_radius_left_m"}) {
         k.emplace_back(key);
       }
       return k;
     }()},
    {"torque_limits", keys({}, recipe::torque_limit_options())},
    {"sensor", keys({"encoders"}, recipe::sensor_options())},
    {"sensor.encoders", keys({}, recipe::encoder_options())},
    {"estimator", keys({"kind"}, recipe::estimator_options())},
    {"events", keys({"time_s"}, recipe::robot_parameter_options())},
    {"excitation", keys({}, recipe::excitation_options())},
};

const std::vector<std::string>& keys_of(const std::string& section) {
  for (const auto& s : kSections) {
    if (s.name == section) return s.keys;
  }
  throw std::logic_error("no scenario section " + section);
}

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kBig = 1e9;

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
  read_options(p, recipe::drivetrain_options(), robot);
  if (auto r = p.number("wheel_radius_right_m", 1e-6, kBig)) d.wheel_radius_right_m = *r;
  if (auto r = p.number("wheel_radius_left_m", 1e-6, kBig)) d.wheel_radius_left_m = *r;
}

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
  for (const std::string& key : keys_of("plant")) {
    const bool mujoco = key == "engine" ||
                        std::find(kMujocoKeys.begin(), kMujocoKeys.end(), key) != kMujocoKeys.end();
    if (!mujoco && p.has(key)) {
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
  for (const char* key : kMujocoKeys) {
    if (p.has(key)) throw p.error(key, "is a key of a MuJoCo robot (engine: mujoco)");
  }
  s.engine = {};
  read_options(p, recipe::robot_parameter_options(), s.robot.parameters);
  read_options(p, recipe::robot_options(), s.robot);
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
  read_options(r, recipe::disturbance_term_options(), t);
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
      r.allow_only(keys({"kind"}, recipe::lemniscate_options()));
      read_options(r, recipe::lemniscate_options(), spec.lemniscate);
      break;
    }
    case sim::TrajectorySpec::Kind::Square: {
      r.allow_only(keys({"kind"}, recipe::square_options()));
      read_options(r, recipe::square_options(), spec.square);
      break;
    }
    case sim::TrajectorySpec::Kind::Circle: {
      r.allow_only(keys({"kind"}, recipe::circle_options()));
      read_options(r, recipe::circle_options(), spec.circle);
      break;
    }
    case sim::TrajectorySpec::Kind::Line: {
      r.allow_only(keys({"kind"}, recipe::line_options()));
      read_options(r, recipe::line_options(), spec.line);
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
  read_options(r, recipe::scenario_options(), s);
  // Without duration_s, one lap of the file's own trajectory (sim::duration), not the base's.
  s.duration_s = r.number("duration_s", kDurationRange.min, kDurationRange.max);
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
  if (r.has("plant")) read_plant(r, s);
  if (r.has("disturbance")) s.robot.disturbance = read_disturbance(r);
  if (r.has("torque_limits")) {
    const YamlReader l = r.child("torque_limits");
    l.allow_only(keys_of("torque_limits"));
    s.robot.limits = {};  // a wheel it does not name has no limit
    read_options(l, recipe::torque_limit_options(), s.robot.limits);
  }
  if (r.has("sensor")) {
    const YamlReader n = r.child("sensor");
    n.allow_only(keys_of("sensor"));
    // The section is the whole sensor: what it does not name is ideal (the seed is the run's).
    const std::uint64_t seed = s.sensor.seed;
    s.sensor = {};
    s.sensor.seed = seed;
    read_options(n, recipe::sensor_options(), s.sensor);
    if (n.has("encoders")) {
      const YamlReader e = n.child("encoders");
      e.allow_only(keys_of("sensor.encoders"));
      s.sensor.encoders.enabled = true;
      read_options(e, recipe::encoder_options(), s.sensor.encoders);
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
    read_options(e, recipe::estimator_options(), s.estimator);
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
      read_options(e, recipe::robot_parameter_options(),
                   current);  // it keeps what it does not name
      s.robot.events.push_back({*t, current});
    }
  }
  if (r.has("excitation")) {
    const YamlReader x = r.child("excitation");
    x.allow_only(keys_of("excitation"));
    read_options(x, recipe::excitation_options(), s.excitation);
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
