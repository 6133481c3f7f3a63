#include "python_plant.hpp"

#include <pybind11/numpy.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "anpc/plant/kinematics.hpp"
#include "anpc/plant/robot.hpp"

namespace py = pybind11;

namespace anpc::python {
namespace {

// A Python reference that the last copy of a scenario may drop on a thread without the GIL.
struct Held {
  py::object object;
  explicit Held(py::object o) : object(std::move(o)) {}
  Held(const Held&) = delete;
  Held& operator=(const Held&) = delete;
  ~Held() {
    if (!Py_IsInitialized()) {
      (void)object.release();  // the interpreter is gone: nothing left to free it in
      return;
    }
    py::gil_scoped_acquire gil;
    object = py::object();
  }
};

// Whether the callable `f` takes the keyword `name` (or any keyword).
bool takes_keyword(const py::object& f, const char* name) {
  try {
    const py::object parameters =
        py::module_::import("inspect").attr("signature")(f).attr("parameters");
    if (parameters.contains(name)) return true;
    const py::object var_keyword =
        py::module_::import("inspect").attr("Parameter").attr("VAR_KEYWORD");
    for (const auto& p : parameters.attr("values")()) {
      if (py::object(p.attr("kind")).equal(var_keyword)) return true;
    }
  } catch (const py::error_already_set&) {
    // A builtin without a signature: call it with the pose only.
  }
  return false;
}

// `n` numbers from a float64 array or any sequence of numbers, for the message `what`.
void read_numbers(const py::handle& o, double* out, std::size_t n, const std::string& what) {
  using Array = py::array_t<double, py::array::c_style>;
  if (n == 1 && PyNumber_Check(o.ptr()) && !PySequence_Check(o.ptr())) {  // a scalar
    out[0] = PyFloat_AsDouble(o.ptr());
    if (out[0] == -1.0 && PyErr_Occurred()) throw py::error_already_set();
    return;
  }
  if (py::isinstance<Array>(o)) {
    const auto a = py::reinterpret_borrow<Array>(o);
    if (static_cast<std::size_t>(a.size()) != n) {
      throw py::value_error(what + ": expected " + std::to_string(n) + " numbers, got " +
                            std::to_string(a.size()));
    }
    std::copy_n(a.data(), n, out);
    return;
  }
  const py::object fast = py::reinterpret_steal<py::object>(
      PySequence_Fast(o.ptr(), "not a sequence"));  // a list or tuple as it is
  if (!fast) {
    PyErr_Clear();
    throw py::type_error(what + ": expected " + std::to_string(n) + " numbers, got " +
                         std::string(py::str(o.get_type())));
  }
  const auto size = static_cast<std::size_t>(PySequence_Fast_GET_SIZE(fast.ptr()));
  if (size != n) {
    // Nested sequences (substep poses as a list of triples): as the array numpy makes of them.
    using Cast = py::array_t<double, py::array::c_style | py::array::forcecast>;
    const Cast a = Cast::ensure(o);
    if (!a) PyErr_Clear();
    if (!a || static_cast<std::size_t>(a.size()) != n) {
      throw py::value_error(what + ": expected " + std::to_string(n) + " numbers, got " +
                            std::to_string(a ? static_cast<std::size_t>(a.size()) : size));
    }
    std::copy_n(a.data(), n, out);
    return;
  }
  PyObject** items = PySequence_Fast_ITEMS(fast.ptr());
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = PyFloat_AsDouble(items[i]);
    if (out[i] == -1.0 && PyErr_Occurred()) throw py::error_already_set();
  }
}

// What state() may hold besides the pose.
constexpr std::array<const char*, 6> kStateKeys = {"pose",         "velocity",      "wheel_speeds",
                                                   "wheel_angles", "substep_poses", "slip_mps"};

std::string state_keys_text() {
  std::string text;
  for (const char* k : kStateKeys) text += std::string(text.empty() ? "" : ", ") + k;
  return text;
}

// The plant of a Python object. Every call into Python takes the GIL: the library runs with it
// released.
class PythonPlant final : public plant::Plant {
 public:
  // With the GIL held.
  PythonPlant(std::shared_ptr<Held> object, const plant::Robot::Settings& settings)
      : object_(std::move(object)), settings_(settings) {
    const py::object& o = object_->object;
    reset_ = o.attr("reset");
    apply_ = o.attr("apply");
    state_ = o.attr("state");
    reset_takes_velocity_ = takes_keyword(reset_, "velocity");
    reset_takes_time_ = takes_keyword(reset_, "t_s");
    if (py::hasattr(o, "substeps")) {
      substeps_ = o.attr("substeps").cast<int>();
      if (substeps_ < 1) {
        throw py::value_error("plant.substeps: expected an integer >= 1, got " +
                              std::to_string(substeps_));
      }
    }
  }
  PythonPlant(const PythonPlant&) = delete;
  PythonPlant& operator=(const PythonPlant&) = delete;
  ~PythonPlant() override {
    if (!Py_IsInitialized()) {
      for (py::object* f : {&reset_, &apply_, &state_}) (void)f->release();
      return;
    }
    py::gil_scoped_acquire gil;
    reset_ = apply_ = state_ = py::object();
  }

  void reset(const PlantState& state, double t_s) override {
    py::gil_scoped_acquire gil;
    const bool moving = state.v_mps != 0.0 || state.omega_radps != 0.0;
    py::dict keywords;
    if (moving && reset_takes_velocity_) {
      keywords["velocity"] = py::make_tuple(state.v_mps, state.omega_radps);
    }
    if (t_s != 0.0 && reset_takes_time_) keywords["t_s"] = t_s;
    const py::tuple arguments =
        py::make_tuple(py::make_tuple(state.x_m, state.y_m, state.theta_rad));
    if (!py::reinterpret_steal<py::object>(
            PyObject_Call(reset_.ptr(), arguments.ptr(), keywords.ptr()))) {
      throw py::error_already_set();
    }
    t_s_ = t_s;
    state_now_ = state;
    read_state(0.0);
    if (!velocity_given_) {  // what the plant was reset to
      state_now_.v_mps = state.v_mps;
      state_now_.omega_radps = state.omega_radps;
      update_wheel_speeds();
    }
  }

  Torques step(const Torques& tau_command, double ts_s, std::span<Pose> poses) override {
    const Torques tau = settings_.limits.clamp(tau_command);
    py::gil_scoped_acquire gil;
    py::array_t<double> torques(2);  // the plant's to keep
    torques.mutable_data()[0] = tau.x();
    torques.mutable_data()[1] = tau.y();
    const py::object applied = apply_(torques, ts_s);
    Torques out = tau;
    if (!applied.is_none()) read_numbers(applied, out.data(), 2, "plant.apply's return");
    t_s_ += ts_s;
    read_state(ts_s);
    // The poses at equal fractions of the sample, from the plant's own.
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const auto at = static_cast<std::size_t>(std::lround(
                          static_cast<double>((i + 1) * static_cast<std::size_t>(substeps_)) /
                          static_cast<double>(poses.size()))) -
                      1;
      poses[i] = substep_poses_[std::min(at, substep_poses_.size() - 1)];
    }
    return out;
  }

  [[nodiscard]] const PlantState& state() const override { return state_now_; }
  [[nodiscard]] Eigen::Vector2d wheel_speeds_radps() const override { return wheel_speeds_; }
  [[nodiscard]] double time_s() const override { return t_s_; }
  [[nodiscard]] plant::TorqueLimits torque_limits() const override { return settings_.limits; }
  [[nodiscard]] double last_peak_slip_mps() const override { return slip_mps_; }
  [[nodiscard]] int substeps_per_sample() const override { return substeps_; }
  [[nodiscard]] plant::PlantFault fault() const override {
    const bool finite = state_now_.pose().allFinite() && std::isfinite(state_now_.v_mps) &&
                        std::isfinite(state_now_.omega_radps);
    return finite ? plant::PlantFault::None : plant::PlantFault::NonFinite;
  }
  [[nodiscard]] bool resets_in_motion() const override { return reset_takes_velocity_; }

 private:
  // The plant's state() after `dt_s` [s] of motion (0 after a reset): what it gives, and the
  // velocity, wheel speeds and angles it leaves out from the poses and the robot's geometry.
  void read_state(double dt_s) {
    const py::object s = state_();
    const Pose before = state_now_.pose();
    const Eigen::Vector2d speeds_before = wheel_speeds_;
    Pose pose;
    velocity_given_ = false;
    bool speeds_given = false, angles_given = false, substeps_given = false;
    slip_mps_ = 0.0;
    if (py::isinstance<py::dict>(s)) {
      const auto d = py::reinterpret_borrow<py::dict>(s);
      std::size_t known = 0;
      const auto item = [&](const char* key) -> py::handle {
        PyObject* v = PyDict_GetItemString(d.ptr(), key);
        if (v != nullptr) ++known;
        return v;
      };
      const py::handle p = item("pose");
      if (!p) throw py::value_error("plant.state(): a dict needs 'pose' (x, y, theta)");
      read_numbers(p, pose.data(), 3, "plant.state()['pose']");
      // Two numbers under `key` into `first` and `second`, when the dict has them.
      const auto pair = [&](const char* key, const char* what, double& first, double& second) {
        const py::handle v = item(key);
        if (!v) return false;
        double two[2];
        read_numbers(v, two, 2, std::string("plant.state()['") + key + "'] " + what);
        first = two[0];
        second = two[1];
        return true;
      };
      velocity_given_ =
          pair("velocity", "(v [m/s], omega [rad/s])", state_now_.v_mps, state_now_.omega_radps);
      speeds_given = pair("wheel_speeds", "(right, left)", wheel_speeds_.x(), wheel_speeds_.y());
      angles_given = pair("wheel_angles", "(right, left)", state_now_.wheel_angle_right_rad,
                          state_now_.wheel_angle_left_rad);
      if (const py::handle v = item("substep_poses")) {
        substep_poses_.resize(static_cast<std::size_t>(substeps_));
        read_numbers(v, substep_poses_.front().data(), 3 * substep_poses_.size(),
                     "plant.state()['substep_poses'] (plant.substeps poses, x, y, theta)");
        substeps_given = true;
      }
      if (const py::handle v = item("slip_mps")) {
        read_numbers(v, &slip_mps_, 1, "plant.state()['slip_mps']");
      }
      if (known != static_cast<std::size_t>(d.size())) {
        for (const auto& [key, value] : d) {
          const std::string k = py::str(key);
          if (std::find_if(kStateKeys.begin(), kStateKeys.end(), [&](const char* known_key) {
                return k == known_key;
              }) == kStateKeys.end()) {
            throw py::value_error("plant.state(): unknown key '" + k + "'; expected " +
                                  state_keys_text());
          }
        }
      }
    } else {
      read_numbers(s, pose.data(), 3, "plant.state() (the pose x, y, theta, or a dict)");
    }
    state_now_.x_m = pose.x();
    state_now_.y_m = pose.y();
    state_now_.theta_rad = pose.z();
    if (!velocity_given_ && dt_s > 0.0) {
      const Eigen::Vector2d v = plant::arc_velocity(before, pose, dt_s);
      state_now_.v_mps = v.x();
      state_now_.omega_radps = v.y();
    }
    if (!speeds_given) update_wheel_speeds();
    if (!angles_given && dt_s > 0.0) {  // the trapezoid rule over the sample
      state_now_.wheel_angle_right_rad += 0.5 * dt_s * (speeds_before.x() + wheel_speeds_.x());
      state_now_.wheel_angle_left_rad += 0.5 * dt_s * (speeds_before.y() + wheel_speeds_.y());
    }
    if (!substeps_given) {
      if (substeps_ > 1 && dt_s > 0.0) {
        throw py::value_error(
            "plant.state(): the plant has substeps = " + std::to_string(substeps_) +
            ", so its state needs 'substep_poses' after apply()");
      }
      substep_poses_.assign(static_cast<std::size_t>(substeps_), pose);
    }
  }

  // Rolling without slip at the state's velocity, on the robot's wheels.
  void update_wheel_speeds() {
    const plant::Parameters& p = settings_.parameters;
    const double half = 0.5 * p.axle_length_m;
    wheel_speeds_ = {(state_now_.v_mps - state_now_.omega_radps * half) / p.wheel_radius_m,
                     (state_now_.v_mps + state_now_.omega_radps * half) / p.wheel_radius_m};
  }

  std::shared_ptr<Held> object_;
  plant::Robot::Settings settings_;
  py::object reset_, apply_, state_;
  bool reset_takes_velocity_ = false, reset_takes_time_ = false;
  int substeps_ = 1;
  PlantState state_now_{};
  Eigen::Vector2d wheel_speeds_{0.0, 0.0};
  bool velocity_given_ = false;
  double slip_mps_ = 0.0;
  double t_s_ = 0.0;
  std::vector<Pose> substep_poses_;
};

// An instance with the protocol's methods (a class with them is a factory).
bool is_plant(const py::handle& o) {
  return !PyType_Check(o.ptr()) && py::hasattr(o, "reset") && py::hasattr(o, "apply") &&
         py::hasattr(o, "state");
}

}  // namespace

plant::EngineSettings python_engine(const py::object& plant) {
  const bool object = is_plant(plant);
  if (!object && !PyCallable_Check(plant.ptr())) {
    throw py::type_error(
        "plant: expected an object with reset(pose), apply(torques, duration_s) and state(), or "
        "a callable that makes one from an anpc.PlantSettings; got " +
        std::string(py::str(plant.get_type())));
  }
  auto held = std::make_shared<Held>(plant);
  plant::EngineSettings engine;
  engine.engine = plant::Engine::Custom;
  engine.custom = std::make_shared<const plant::PlantFactory>(
      [held, object](const plant::Robot::Settings& settings) -> std::unique_ptr<plant::Plant> {
        py::gil_scoped_acquire gil;
        if (object) return std::make_unique<PythonPlant>(held, settings);
        py::object made = held->object(py::cast(settings));
        if (!is_plant(made)) {
          throw py::type_error("plant: the factory's result has no reset, apply and state; got " +
                               std::string(py::str(made.get_type())));
        }
        return std::make_unique<PythonPlant>(std::make_shared<Held>(std::move(made)), settings);
      });
  return engine;
}

}  // namespace anpc::python
