#include "anpc/plant/mujoco_plant.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace anpc::plant {

std::string_view to_string(Engine engine) {
  switch (engine) {
    case Engine::Mujoco:
      return "mujoco";
    case Engine::Custom:
      return "custom";
    case Engine::Catalogue:
      break;
  }
  return "catalogue";
}

std::optional<Engine> engine_from_string(std::string_view s) {
  if (s == "catalogue") return Engine::Catalogue;
  if (s == "mujoco") return Engine::Mujoco;
  return std::nullopt;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Tilt past which the robot has flipped: the chassis's up axis below cos(60 degrees).
constexpr double kFlippedUpZ = 0.5;

// MuJoCo's default warning handler writes MUJOCO_LOG.TXT into the working directory; the
// library writes no file. The warnings are counted in mjData::warning, which the plant reads.
void count_only(const char* /*message*/) {}

std::mutex& loader_mutex() {
  // mj_loadXML keeps a global parser state: one load at a time.
  static std::mutex m;
  return m;
}

}  // namespace

namespace mujoco_detail {
struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// What the plant needs of the file, by index.
struct Layout {
  int chassis = -1;
  int free_qpos = -1, free_dof = -1;
  // Index 0: the wheel the project's tau_R drives (the file's left_joint, at +y); 1: tau_L's
  // (right_joint, at -y).
  std::array<int, 2> qpos{}, dof{}, actuator{}, geom{};
  std::array<double, 2> torque_per_ctrl{};  // gain times gear
  std::array<double, 2> limit_Nm{kInf, kInf};
};
}  // namespace mujoco_detail

namespace {
using mujoco_detail::DataPtr;
using mujoco_detail::Layout;
using mujoco_detail::ModelPtr;

std::string file_of(const MujocoSettings& s) {
  return "robot file '" + (s.model_file.empty() ? std::string("(in memory)") : s.model_file) + "'";
}

[[noreturn]] void fail(const MujocoSettings& s, const std::string& what) {
  throw std::invalid_argument(file_of(s) + ": " + what);
}

ModelPtr load(const MujocoSettings& s) {
  static std::once_flag handlers;
  std::call_once(handlers, [] { mju_user_warning = count_only; });
  if (s.model_xml.empty()) fail(s, "is empty");
  if (s.model_xml.size() > static_cast<std::size_t>(std::numeric_limits<int>::max() / 2)) {
    fail(s, "is too large");
  }
  // MuJoCo parses the text from its virtual file system: the library reads no file.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  constexpr const char* kName = "robot.xml";
  const int size = static_cast<int>(s.model_xml.size());
  if (mj_makeEmptyFileVFS(vfs.get(), kName, size) != 0) fail(s, "MuJoCo could not hold it");
  const int index = mj_findFileVFS(vfs.get(), kName);
  std::memcpy(vfs->filedata[index], s.model_xml.data(), s.model_xml.size());
  std::array<char, 1024> error{};
  mjModel* m = nullptr;
  {
    const std::lock_guard lock(loader_mutex());
    m = mj_loadXML(kName, vfs.get(), error.data(), static_cast<int>(error.size()));
  }
  mj_deleteVFS(vfs.get());
  if (m == nullptr) {
    std::string message(error.data());
    while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) {
      message.pop_back();
    }
    for (char& c : message) {
      if (c == '\n') c = ' ';
    }
    fail(s, "MuJoCo: " + (message.empty() ? std::string("could not load it") : message));
  }
  return ModelPtr(m);
}

bool in_subtree(const mjModel* m, int body, int root) {
  for (int b = body; b > 0; b = m->body_parentid[b]) {
    if (b == root) return true;
  }
  return root == 0;
}

int hinge(const mjModel* m, const MujocoSettings& s, const std::string& name) {
  const int j = mj_name2id(m, mjOBJ_JOINT, name.c_str());
  if (j < 0) fail(s, "has no joint '" + name + "'");
  if (m->jnt_type[j] != mjJNT_HINGE) fail(s, "joint '" + name + "' is not a hinge");
  return j;
}

Layout layout_of(const mjModel* m, const MujocoSettings& s) {
  Layout l;
  l.chassis = mj_name2id(m, mjOBJ_BODY, s.body.c_str());
  if (l.chassis < 0) fail(s, "has no body '" + s.body + "'");
  const int first_joint = m->body_jntadr[l.chassis];
  if (m->body_jntnum[l.chassis] < 1 || m->jnt_type[first_joint] != mjJNT_FREE) {
    fail(s, "body '" + s.body + "' has no free joint");
  }
  if (m->body_parentid[l.chassis] != 0)
    fail(s, "body '" + s.body + "' is not a child of the world");
  l.free_qpos = m->jnt_qposadr[first_joint];
  l.free_dof = m->jnt_dofadr[first_joint];
  const std::array<const std::string*, 2> names{&s.left_joint, &s.right_joint};
  for (int w = 0; w < 2; ++w) {
    const std::string& name = *names[w];
    const int j = hinge(m, s, name);
    const int body = m->jnt_bodyid[j];
    if (!in_subtree(m, body, l.chassis) || body == l.chassis) {
      fail(s, "joint '" + name + "' is not on a wheel of body '" + s.body + "'");
    }
    l.qpos[w] = m->jnt_qposadr[j];
    l.dof[w] = m->jnt_dofadr[j];
    if (m->body_geomnum[body] < 1) fail(s, "the wheel of joint '" + name + "' has no geom");
    l.geom[w] = m->body_geomadr[body];
    const int type = m->geom_type[l.geom[w]];
    if (type != mjGEOM_CYLINDER && type != mjGEOM_SPHERE) {
      fail(s, "the first geom of the wheel of joint '" + name + "' is not a cylinder or a sphere");
    }
    l.actuator[w] = -1;
    for (int a = 0; a < m->nu; ++a) {
      if (m->actuator_trntype[a] == mjTRN_JOINT && m->actuator_trnid[2 * a] == j) {
        if (l.actuator[w] >= 0) fail(s, "joint '" + name + "' has more than one actuator");
        l.actuator[w] = a;
      }
    }
    const int a = l.actuator[w];
    if (a < 0) fail(s, "joint '" + name + "' has no motor actuator");
    if (m->actuator_dyntype[a] != mjDYN_NONE || m->actuator_gaintype[a] != mjGAIN_FIXED ||
        m->actuator_biastype[a] != mjBIAS_NONE) {
      fail(s, "the actuator of joint '" + name + "' is not a motor (a torque, no dynamics)");
    }
    const double gain = m->actuator_gainprm[a * mjNGAIN];
    const double gear = m->actuator_gear[6 * a];
    if (!(std::abs(gain * gear) > 0.0)) fail(s, "the motor of joint '" + name + "' has no gain");
    l.torque_per_ctrl[w] = gain * gear;
    double limit = kInf;
    if (m->actuator_ctrllimited[a]) {
      const double lo = m->actuator_ctrlrange[2 * a], hi = m->actuator_ctrlrange[2 * a + 1];
      if (!(lo < 0.0 && hi > 0.0)) fail(s, "the ctrlrange of joint '" + name + "' excludes 0");
      limit = std::min(-lo, hi) * std::abs(gain * gear);
    }
    if (m->actuator_forcelimited[a]) {
      const double lo = m->actuator_forcerange[2 * a], hi = m->actuator_forcerange[2 * a + 1];
      limit = std::min(limit, std::min(-lo, hi) * std::abs(gear));
    }
    l.limit_Nm[w] = limit;
  }
  return l;
}

// The heading (yaw about +z) of a unit quaternion (w, x, y, z).
double yaw_of(const double* quat) {
  return std::atan2(2.0 * (quat[0] * quat[3] + quat[1] * quat[2]),
                    1.0 - 2.0 * (quat[2] * quat[2] + quat[3] * quat[3]));
}

// Rotation matrix (row-major) of a unit quaternion (w, x, y, z).
std::array<double, 9> rotation(const double* q) {
  std::array<double, 9> r{};
  mju_quat2Mat(r.data(), q);
  return r;
}

MujocoRobotDescription describe(const mjModel* m, mjData* d, const Layout& l,
                                const MujocoSettings& s) {
  mj_forward(m, d);
  MujocoRobotDescription out;
  out.timestep_s = m->opt.timestep;
  const double* origin = d->xpos + 3 * l.chassis;
  const std::array<double, 9> frame = rotation(d->xquat + 4 * l.chassis);
  // Offsets from the axle centre in the chassis frame: R^T (p - origin).
  const auto in_chassis = [&](const double* p) {
    const double dx = p[0] - origin[0], dy = p[1] - origin[1], dz = p[2] - origin[2];
    return std::array<double, 3>{frame[0] * dx + frame[3] * dy + frame[6] * dz,
                                 frame[1] * dx + frame[4] * dy + frame[7] * dz,
                                 frame[2] * dx + frame[5] * dy + frame[8] * dz};
  };
  double mass = 0.0, yaw_inertia = 0.0, ahead = 0.0;
  for (int b = 1; b < m->nbody; ++b) {
    if (!in_subtree(m, b, l.chassis)) continue;
    const double mb = m->body_mass[b];
    const double* r = d->ximat + 9 * b;
    const double* inertia = m->body_inertia + 3 * b;
    // The world z row of R diag(I) R^T.
    for (int k = 0; k < 3; ++k) yaw_inertia += r[6 + k] * r[6 + k] * inertia[k];
    const std::array<double, 3> c = in_chassis(d->xipos + 3 * b);
    yaw_inertia += mb * (c[0] * c[0] + c[1] * c[1]);
    mass += mb;
    ahead += mb * c[0];
  }
  if (!(mass > 0.0) || !(yaw_inertia > 0.0)) fail(s, "the robot has no mass or no yaw inertia");
  const std::array<double, 3> tau_r_wheel = in_chassis(d->geom_xpos + 3 * l.geom[0]);
  const std::array<double, 3> tau_l_wheel = in_chassis(d->geom_xpos + 3 * l.geom[1]);
  if (!(tau_l_wheel[1] < 0.0 && tau_r_wheel[1] > 0.0)) {
    fail(s, "joint '" + s.right_joint + "' must be on the wheel at -y, '" + s.left_joint +
                "' on the wheel at +y");
  }
  out.parameters.mass_kg = mass;
  out.parameters.inertia_kgm2 = yaw_inertia;
  out.parameters.axle_length_m = tau_r_wheel[1] - tau_l_wheel[1];
  out.parameters.wheel_radius_m = 0.5 * (m->geom_size[3 * l.geom[0]] + m->geom_size[3 * l.geom[1]]);
  out.limits = {l.limit_Nm[0], l.limit_Nm[1]};
  out.centre_of_mass_ahead_m = ahead / mass;
  return out;
}

}  // namespace

struct MujocoPlant::Sim {
  mujoco_detail::ModelPtr model;
  mujoco_detail::DataPtr data;
  mujoco_detail::Layout layout;
  std::vector<double> body_mass0, body_inertia0;  // the file's, restored on reset
  double timestep0_s = 0.0;
  std::vector<double> qpos_rest;                 // the robot settled on the floor
  double height0_m = 0.0;                        // the chassis's z at rest
  std::array<double, 4> quat0{1, 0, 0, 0};       // its orientation at rest, heading 0
  double mass_kg = 0.0, yaw_inertia_kgm2 = 0.0;  // the whole robot's now
  int yaw_body = -1;  // the body of the robot with the largest yaw inertia of its own
};

MujocoRobotDescription describe_mujoco_robot(const MujocoSettings& settings) {
  const ModelPtr m = load(settings);
  const DataPtr d(mj_makeData(m.get()));
  if (!d) fail(settings, "MuJoCo could not make its data");
  return describe(m.get(), d.get(), layout_of(m.get(), settings), settings);
}

MujocoPlant::MujocoPlant(const MujocoSettings& settings, const Robot::Settings& robot)
    : sim_(std::make_unique<Sim>()), robot_(robot) {
  robot_.limits.validate();
  Sim& s = *sim_;
  s.model = load(settings);
  s.data.reset(mj_makeData(s.model.get()));
  if (!s.data) fail(settings, "MuJoCo could not make its data");
  const mjModel* m = s.model.get();
  s.layout = layout_of(m, settings);
  description_ = describe(m, s.data.get(), s.layout, settings);
  limits_ = description_.limits.tightest(robot_.limits);
  s.body_mass0.assign(m->body_mass, m->body_mass + m->nbody);
  s.body_inertia0.assign(m->body_inertia, m->body_inertia + 3 * m->nbody);
  s.timestep0_s = m->opt.timestep;
  s.yaw_body = s.layout.chassis;
  for (int b = s.layout.chassis + 1; b < m->nbody; ++b) {
    if (in_subtree(m, b, s.layout.chassis) &&
        m->body_inertia[3 * b + 2] > m->body_inertia[3 * s.yaw_body + 2]) {
      s.yaw_body = b;
    }
  }
  settle();
  // Events: sorted, and only the mass and the yaw inertia may change.
  auto& events = robot_.events;
  std::stable_sort(
      events.begin(), events.end(),
      [](const ParameterEvent& a, const ParameterEvent& b) { return a.time_s < b.time_s; });
  const Parameters& p = description_.parameters;
  for (const ParameterEvent& e : events) {
    e.parameters.validate();
    const auto differs = [](double a, double b) { return std::abs(a - b) > 1e-9 * std::abs(b); };
    if (differs(e.parameters.axle_length_m, p.axle_length_m) ||
        differs(e.parameters.wheel_radius_m, p.wheel_radius_m)) {
      fail(settings, "an event at t = " + std::to_string(e.time_s) +
                         " s changes the wheel radius or separation, which a MuJoCo robot "
                         "cannot change during a run (only mass_kg and inertia_kgm2)");
    }
    const double chassis_mass = s.body_mass0[s.layout.chassis] + e.parameters.mass_kg - p.mass_kg;
    if (!(chassis_mass > 0.0)) {
      fail(settings, "an event's mass_kg leaves the chassis no mass");
    }
  }
  reset(PlantState{}, 0.0);
}

MujocoPlant::~MujocoPlant() = default;

const mjModel_* MujocoPlant::model() const { return sim_->model.get(); }
const mjData_* MujocoPlant::data() const { return sim_->data.get(); }

void MujocoPlant::settle() {
  // The robot of the file, left on the floor for a second with its motors off: its wheels and
  // caster then press on the floor with their weight from the first step of a run (placed just
  // touching, the first step would have no normal force and the motors would spin the wheels).
  Sim& s = *sim_;
  const mjModel* m = s.model.get();
  mjData* d = s.data.get();
  mj_resetData(m, d);
  const auto steps = static_cast<int>(std::ceil(1.0 / m->opt.timestep));
  for (int i = 0; i < steps; ++i) mj_step(m, d);
  const Layout& l = s.layout;
  s.qpos_rest.assign(d->qpos, d->qpos + m->nq);
  s.height0_m = d->qpos[l.free_qpos + 2];
  // Its orientation with the heading taken out: the tilt alone.
  const double* q = d->qpos + l.free_qpos + 3;
  const double heading = yaw_of(q);
  const double unturn[4] = {std::cos(0.5 * heading), 0.0, 0.0, -std::sin(0.5 * heading)};
  mju_mulQuat(s.quat0.data(), unturn, q);
  mju_normalize4(s.quat0.data());
}

void MujocoPlant::apply_events_through(double t_s) {
  Sim& s = *sim_;
  mjModel* m = s.model.get();
  const Parameters& p = description_.parameters;
  while (next_event_ < robot_.events.size() && robot_.events[next_event_].time_s <= t_s) {
    const Parameters& e = robot_.events[next_event_].parameters;
    const int c = s.layout.chassis;
    // The added mass sits at the chassis's centre of mass; the yaw inertia the event's
    // whole-robot figure asks beyond the mass's own offset from the axle goes to the body that
    // carries the most of it (about its own vertical principal axis).
    const double added_mass = e.mass_kg - p.mass_kg;
    m->body_mass[c] = s.body_mass0[c] + added_mass;
    const double* com = m->body_ipos + 3 * c;
    const double offset2 = com[0] * com[0] + com[1] * com[1];
    const double added_inertia = e.inertia_kgm2 - p.inertia_kgm2 - added_mass * offset2;
    const int b = s.yaw_body;
    m->body_inertia[3 * b + 2] = std::max(1e-12, s.body_inertia0[3 * b + 2] + added_inertia);
    s.mass_kg = e.mass_kg;
    s.yaw_inertia_kgm2 = e.inertia_kgm2;
    ++next_event_;
  }
}

void MujocoPlant::reset(const PlantState& state, double t_s) {
  Sim& s = *sim_;
  mjModel* m = s.model.get();
  mjData* d = s.data.get();
  std::copy(s.body_mass0.begin(), s.body_mass0.end(), m->body_mass);
  std::copy(s.body_inertia0.begin(), s.body_inertia0.end(), m->body_inertia);
  s.mass_kg = description_.parameters.mass_kg;
  s.yaw_inertia_kgm2 = description_.parameters.inertia_kgm2;
  next_event_ = 0;
  apply_events_through(t_s);
  mj_resetData(m, d);
  std::copy(s.qpos_rest.begin(), s.qpos_rest.end(), d->qpos);
  const Layout& l = s.layout;
  double* q = d->qpos + l.free_qpos;
  q[0] = state.x_m;
  q[1] = state.y_m;
  q[2] = s.height0_m;
  const double yaw[4] = {std::cos(0.5 * state.theta_rad), 0.0, 0.0,
                         std::sin(0.5 * state.theta_rad)};
  mju_mulQuat(q + 3, yaw, s.quat0.data());
  mju_normalize4(q + 3);
  // The free joint's linear velocity is in the world frame, its angular velocity in the body's.
  double* v = d->qvel + l.free_dof;
  v[0] = state.v_mps * std::cos(state.theta_rad);
  v[1] = state.v_mps * std::sin(state.theta_rad);
  v[2] = 0.0;
  const double omega_world[3] = {0.0, 0.0, state.omega_radps};
  double inverse[4];
  mju_negQuat(inverse, q + 3);
  mju_rotVecQuat(v + 3, omega_world, inverse);
  // The wheels roll without slip: tau_R's wheel (at +y) inside a counter-clockwise turn.
  const Parameters& p = description_.parameters;
  const double half_turn = 0.5 * state.omega_radps * p.axle_length_m;
  d->qpos[l.qpos[0]] = state.wheel_angle_right_rad;
  d->qpos[l.qpos[1]] = state.wheel_angle_left_rad;
  d->qvel[l.dof[0]] = (state.v_mps - half_turn) / p.wheel_radius_m;
  d->qvel[l.dof[1]] = (state.v_mps + half_turn) / p.wheel_radius_m;
  d->time = t_s;
  mj_forward(m, d);
  time_s_ = t_s;
  state_ = state;
  peak_slip_mps_ = 0.0;
  fault_ = PlantFault::None;
  read_state();
}

void MujocoPlant::read_state() {
  const Sim& s = *sim_;
  const mjData* d = s.data.get();
  const Layout& l = s.layout;
  const double* q = d->qpos + l.free_qpos;
  const std::array<double, 9> r = rotation(q + 3);
  // Heading of the chassis's x axis, continuous from the last state.
  const double heading = std::atan2(r[3], r[0]);
  const double theta = state_.theta_rad + wrap_angle(heading - state_.theta_rad);
  const double* v = d->qvel + l.free_dof;
  state_.x_m = q[0];
  state_.y_m = q[1];
  state_.theta_rad = theta;
  state_.v_mps = v[0] * std::cos(theta) + v[1] * std::sin(theta);
  state_.omega_radps = r[6] * v[3] + r[7] * v[4] + r[8] * v[5];
  state_.wheel_angle_right_rad = d->qpos[l.qpos[0]];
  state_.wheel_angle_left_rad = d->qpos[l.qpos[1]];
}

Eigen::Vector2d MujocoPlant::wheel_speeds_radps() const {
  const mjData* d = sim_->data.get();
  return {d->qvel[sim_->layout.dof[0]], d->qvel[sim_->layout.dof[1]]};
}

Torques MujocoPlant::step(const Torques& tau_command, double ts_s, std::span<Pose> substep_poses) {
  Sim& s = *sim_;
  mjModel* m = s.model.get();
  mjData* d = s.data.get();
  const Layout& l = s.layout;
  const Torques tau = limits_.clamp(tau_command);
  const int steps = std::max(1, static_cast<int>(std::ceil(ts_s / s.timestep0_s - 1e-9)));
  const double h = ts_s / steps;
  m->opt.timestep = h;
  d->ctrl[l.actuator[0]] = tau.x() / l.torque_per_ctrl[0];
  d->ctrl[l.actuator[1]] = tau.y() / l.torque_per_ctrl[1];
  const int badqacc = d->warning[mjWARN_BADQACC].number;
  const std::size_t poses = substep_poses.size();
  std::size_t next_pose = 0;
  double peak_slip = 0.0;
  double* force = d->xfrc_applied + 6 * l.chassis;
  const double* q = d->qpos + l.free_qpos;
  for (int i = 0; i < steps; ++i) {
    const double t = time_s_ + i * h;
    apply_events_through(t);
    // The disturbance (d_v, d_omega) as a force along the heading and a yaw torque, at the
    // middle of the MuJoCo step.
    const Eigen::Vector2d dist = robot_.disturbance.value(t + 0.5 * h);
    const double heading = yaw_of(q + 3);
    force[0] = s.mass_kg * dist.x() * std::cos(heading);
    force[1] = s.mass_kg * dist.x() * std::sin(heading);
    force[5] = s.yaw_inertia_kgm2 * dist.y();
    mj_step(m, d);
    // Slip at the state the step started from (mj_step's velocities are of that state): the
    // speed over the ground of each wheel's lowest point.
    for (int w = 0; w < 2; ++w) {
      double vel[6];
      mj_objectVelocity(m, d, mjOBJ_GEOM, l.geom[w], vel, 0);
      const double radius = m->geom_size[3 * l.geom[w]];
      peak_slip =
          std::max(peak_slip, std::hypot(vel[3] - radius * vel[1], vel[4] + radius * vel[0]));
    }
    while (next_pose < poses &&
           static_cast<std::size_t>(i + 1) * poses >= (next_pose + 1) * steps) {
      const double yaw = yaw_of(q + 3);
      substep_poses[next_pose++] =
          Pose(q[0], q[1], state_.theta_rad + wrap_angle(yaw - state_.theta_rad));
    }
  }
  std::fill_n(force, 6, 0.0);
  time_s_ += ts_s;
  apply_events_through(time_s_);
  peak_slip_mps_ = peak_slip;
  read_state();
  bool finite = d->warning[mjWARN_BADQACC].number == badqacc;
  for (int i = 0; i < m->nq && finite; ++i) finite = std::isfinite(d->qpos[i]);
  for (int i = 0; i < m->nv && finite; ++i) finite = std::isfinite(d->qvel[i]);
  const std::array<double, 9> r = rotation(q + 3);
  if (!finite) {
    fault_ = PlantFault::NonFinite;
  } else if (r[8] < kFlippedUpZ) {
    fault_ = PlantFault::Flipped;
  } else if (q[2] - s.height0_m > description_.parameters.wheel_radius_m) {
    fault_ = PlantFault::LeftFloor;
  }
  return tau;
}

}  // namespace anpc::plant
