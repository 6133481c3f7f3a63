// The parts of a closed loop for a loop written in Python: the reference, the catalogue plant,
// the sensor, the controllers and the estimator, each the library's own behind a small class.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "anpc/plant/kinematics.hpp"
#include "anpc/recipe/run.hpp"
#include "anpc/sim/closed_loop.hpp"
#include "anpc/sim/scenario.hpp"
#include "convert.hpp"
#include "io/error.hpp"
#include "io/number_text.hpp"
#include "python_plant.hpp"
#include "tool/common.hpp"
#include "tool/controller_spec.hpp"

namespace anpc::python {
namespace {

Pose pose_of(const Array& a, const char* what) {
  if (a.size() != 3) throw py::value_error(std::string(what) + ": expected 3 numbers");
  return {a.data()[0], a.data()[1], a.data()[2]};
}

Pose pose_of(const py::object& o, const char* what) {
  const Array a = Array::ensure(o);
  if (!a) throw py::value_error(std::string(what) + ": expected 3 numbers");
  return pose_of(a, what);
}

// The Python objects of the statuses, made once: a step returns one of them rather than a new
// enum instance.
py::object status_object(Status s) {
  static const std::array<PyObject*, 5> objects = [] {
    std::array<PyObject*, 5> o{};
    for (std::size_t i = 0; i < o.size(); ++i) {
      o[i] = py::cast(static_cast<Status>(i)).release().ptr();  // kept for the process's life
    }
    return o;
  }();
  return py::reinterpret_borrow<py::object>(objects[static_cast<std::size_t>(s)]);
}

Eigen::Vector2d pair_of(const py::object& o, const char* what) {
  const Array a = Array::ensure(o);
  if (!a || a.size() != 2) throw py::value_error(std::string(what) + ": expected 2 numbers");
  return {a.data()[0], a.data()[1]};
}

py::array_t<double> array_of(const auto& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) a.mutable_data()[i] = v[i];
  return a;
}

// The scenario's reference trajectory, built-in or from arrays.
struct Trajectory {
  std::shared_ptr<const trajectory::Trajectory> reference;
};

// The catalogue robot (its parameters, disturbance, limits, events, drivetrain) of a scenario or
// of the robot settings a plant factory is given. It has the plant protocol's reset, apply and
// state (python_plant.hpp), so that a Python plant can be made of it.
class Plant {
 public:
  explicit Plant(const Scenario& s) {
    const sim::ClosedLoopSettings c =
        sim::closed_loop_settings(s.scenario, *tool::load_trajectory(s.scenario));
    robot_.emplace(c.robot);
    sample_time_s_ = c.sample_time_s;
    initial_pose_ = c.initial_pose;
    start();
  }
  explicit Plant(const plant::Robot::Settings& settings) {
    robot_.emplace(settings);
    start();
  }
  void reset(const py::object& pose, double t_s, const py::object& velocity) {
    const Pose q = pose.is_none() ? initial_pose_ : pose_of(pose, "pose");
    const Eigen::Vector2d v =
        velocity.is_none() ? Eigen::Vector2d::Zero() : pair_of(velocity, "velocity (v, omega)");
    robot_->reset({q.x(), q.y(), q.z(), v.x(), v.y()}, t_s);
    applied_.setZero();
    std::fill(substep_poses_.begin(), substep_poses_.end(), q);
  }
  py::tuple step(const py::object& torques, const std::optional<double>& ts_s) {
    if (!ts_s && !sample_time_s_) {
      throw py::value_error("ts_s: a plant made of PlantSettings has no Ts of its own; give it");
    }
    apply(torques, ts_s ? *ts_s : *sample_time_s_);
    return py::make_tuple(pose(), velocity());
  }
  py::array_t<double> apply(const py::object& torques, double duration_s) {
    if (!(duration_s > 0.0) || !std::isfinite(duration_s)) {
      throw py::value_error("duration_s: expected a time > 0 [s]");
    }
    applied_ = robot_->step(pair_of(torques, "torques"), duration_s, substep_poses_);
    return applied();
  }
  // The protocol's state(): all the catalogue robot knows.
  [[nodiscard]] py::dict state() const {
    py::dict d;
    d["pose"] = pose();
    d["velocity"] = velocity();
    d["wheel_speeds"] = array_of(robot_->wheel_speeds_radps());
    d["wheel_angles"] = wheel_angles();
    py::array_t<double> poses({substep_poses_.size(), std::size_t{3}});
    std::copy_n(substep_poses_.front().data(), 3 * substep_poses_.size(), poses.mutable_data());
    d["substep_poses"] = poses;
    return d;
  }
  [[nodiscard]] py::array_t<double> pose() const { return array_of(robot_->state().pose()); }
  [[nodiscard]] py::array_t<double> velocity() const {
    return array_of(Eigen::Vector2d(robot_->state().v_mps, robot_->state().omega_radps));
  }
  [[nodiscard]] py::array_t<double> wheel_angles() const {
    const PlantState& s = robot_->state();
    return array_of(Eigen::Vector2d(s.wheel_angle_right_rad, s.wheel_angle_left_rad));
  }
  [[nodiscard]] py::array_t<double> applied() const { return array_of(applied_); }
  [[nodiscard]] const plant::Robot& robot() const { return *robot_; }
  [[nodiscard]] std::optional<double> sample_time_s() const { return sample_time_s_; }
  [[nodiscard]] int substeps() const { return robot_->substeps_per_sample(); }

 private:
  void start() {
    substep_poses_.resize(static_cast<std::size_t>(robot_->substeps_per_sample()));
    reset(py::none(), 0.0, py::none());
  }

  std::optional<plant::Robot> robot_;
  std::optional<double> sample_time_s_;
  Pose initial_pose_ = Pose::Zero();
  Torques applied_{0, 0};
  std::vector<Pose> substep_poses_;  // of the last step, at the ends of its panels
};

// The scenario's sensor: what a controller is given of the plant.
class Sensor {
 public:
  explicit Sensor(const Scenario& s)
      : settings_(sim::closed_loop_settings(s.scenario, *tool::load_trajectory(s.scenario)).sensor),
        sensor_(settings_) {}
  void reset(const py::object& state, const py::object& wheel_angles) {
    sensor_.reset(state_of(state, wheel_angles, "Sensor.reset"));
  }
  py::tuple measure(const py::object& state, double since_last_s, const py::object& wheel_angles) {
    const plant::Measurement m =
        sensor_.measure(state_of(state, wheel_angles, "Sensor.measure"), since_last_s);
    return py::make_tuple(array_of(m.pose), m.has_wheel_speeds
                                                ? py::object(array_of(m.wheel_speeds_radps))
                                                : py::none());
  }

 private:
  // An anpc.Plant's true state, or any plant's pose (x, y, theta) with, for the encoders, its
  // wheels' angles (right, left) [rad].
  PlantState state_of(const py::object& state, const py::object& wheel_angles,
                      const char* what) const {
    if (py::isinstance<Plant>(state)) return state.cast<const Plant&>().robot().state();
    if (py::isinstance<py::dict>(state)) {  // a plant protocol's state()
      const auto d = state.cast<py::dict>();
      if (!d.contains("pose")) {
        throw py::value_error(std::string(what) + ": a state dict needs 'pose' (x, y, theta)");
      }
      return state_of(d["pose"],
                      d.contains("wheel_angles") ? py::object(d["wheel_angles"]) : wheel_angles,
                      what);
    }
    const Pose p = pose_of(state, what);
    PlantState s;
    s.x_m = p.x();
    s.y_m = p.y();
    s.theta_rad = p.z();
    if (!wheel_angles.is_none()) {
      const Eigen::Vector2d w = pair_of(wheel_angles, "wheel_angles");
      s.wheel_angle_right_rad = w.x();
      s.wheel_angle_left_rad = w.y();
    } else if (settings_.encoders.enabled) {
      throw py::value_error(std::string(what) +
                            ": the sensor has encoders: give wheel_angles (right, left) [rad]");
    }
    return s;
  }

  plant::SensorSettings settings_;
  plant::PoseSensor sensor_;
};

// A controller of recipe::build_controller with the networks it runs through, and the output of
// its last step, which it owns so that a step allocates nothing on the C++ side.
class Controller {
 public:
  Controller(const Scenario& s, const py::object& controller, const py::object& horizon,
             const py::object& identifier, const py::object& feedforward, const py::dict& options)
      : spec_(controller_over(s.controller, controller, horizon, options, "anpc.Controller")) {
    spec_.apply_scenario(s.scenario);
    models_ = std::make_unique<recipe::TrainedModels>(
        recipe::train_models(s.scenario, spec_, models_of(identifier, feedforward)));
    bundle_ = recipe::build_controller(spec_, *models_);
    const auto reference = tool::load_trajectory(s.scenario);
    bundle_.controller->reset(sim::initial_pose(s.scenario, *reference));
  }
  void reset(const py::object& pose) { bundle_.controller->reset(pose_of(pose, "pose")); }
  py::tuple step(const Array& measurement, const Array& window, double t_s,
                 const py::object& last_applied, const py::object& wheel_speeds) {
    if (window.ndim() != 2 || window.shape(1) != 3 || window.shape(0) < horizon() + 1) {
      throw py::value_error("reference_window: expected an array of shape (n, 3) with n >= " +
                            std::to_string(horizon() + 1) + " (horizon + 1)");
    }
    control::ControlInput in;
    in.t_s = t_s;
    in.measured_pose = pose_of(measurement, "measurement");
    if (!wheel_speeds.is_none()) {
      in.has_wheel_speeds = true;
      in.wheel_speeds_radps = pair_of(wheel_speeds, "wheel_speeds");
    }
    in.reference = std::span<const Pose>(reinterpret_cast<const Pose*>(window.data()),
                                         static_cast<std::size_t>(window.shape(0)));
    if (!last_applied.is_none()) in.last_applied = pair_of(last_applied, "last_applied");
    const Status status = bundle_.controller->step(in, out_);
    return py::make_tuple(array_of(out_.tau), status_object(status));
  }
  // The mean wall time [s] of `count` C++ steps on these inputs, without Python in between:
  // what step() adds to it is the binding's cost (docs/python.md).
  double time_steps(const Array& measurement, const Array& window, double t_s, int count) {
    control::ControlInput in;
    in.t_s = t_s;
    in.measured_pose = pose_of(measurement, "measurement");
    in.reference = std::span<const Pose>(reinterpret_cast<const Pose*>(window.data()),
                                         static_cast<std::size_t>(window.shape(0)));
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < count; ++i) bundle_.controller->step(in, out_);
    const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
    return elapsed.count() / std::max(count, 1);
  }
  [[nodiscard]] int horizon() const { return bundle_.controller->horizon(); }
  [[nodiscard]] std::string name() const { return std::string(bundle_.controller->name()); }
  [[nodiscard]] const control::ControlOutput& last() const { return out_; }

 private:
  recipe::ControllerSpec spec_;
  std::unique_ptr<recipe::TrainedModels> models_;  // the bundle refers to them
  recipe::ControllerBundle bundle_;
  control::ControlOutput out_;
};

// The scenario's state estimator (estimation::StateEstimator) on the predictor of its anpc
// controller: what the controller makes of the measurements before it optimises.
class Estimator {
 public:
  Estimator(const Scenario& s, const py::object& predictor, const py::object& identifier,
            py::dict options) {
    if (!predictor.is_none()) options["predictor"] = predictor;
    spec_ = controller_over(s.controller, py::str("anpc"), py::none(), options, "anpc.Estimator");
    spec_.apply_scenario(s.scenario);
    recipe::ControllerSpec no_feedforward = spec_;  // the estimator needs the predictor only
    no_feedforward.feedforward = recipe::FeedforwardKind::None;
    models_ = std::make_unique<recipe::TrainedModels>(
        recipe::train_models(s.scenario, no_feedforward, models_of(identifier, py::none())));
    predictor_ = recipe::build_predictor(spec_, *models_);
    // The controller's estimator, at its sample time (control::ControlContext).
    estimator_ = std::make_unique<estimation::StateEstimator>(spec_.context.estimator, *predictor_);
    estimator_->reset(sim::initial_pose(s.scenario, *tool::load_trajectory(s.scenario)));
  }
  void reset(const py::object& pose) { estimator_->reset(pose_of(pose, "pose")); }
  py::object update(const Array& measurement, const py::object& last_applied,
                    const py::object& wheel_speeds) {
    plant::Measurement m;
    m.pose = pose_of(measurement, "measurement");
    if (!wheel_speeds.is_none()) {
      m.has_wheel_speeds = true;
      m.wheel_speeds_radps = pair_of(wheel_speeds, "wheel_speeds");
    }
    const Torques tau =
        last_applied.is_none() ? Torques(0, 0) : pair_of(last_applied, "last_applied");
    return status_object(estimator_->update(m, tau));
  }
  [[nodiscard]] const estimation::StateEstimator& get() const { return *estimator_; }
  [[nodiscard]] const recipe::TrainedModels& models() const { return *models_; }

 private:
  recipe::ControllerSpec spec_;
  std::unique_ptr<recipe::TrainedModels> models_;  // the predictor refers to them
  std::unique_ptr<control::Predictor> predictor_;
  std::unique_ptr<estimation::StateEstimator> estimator_;
};

}  // namespace

void bind_loop(py::module_& m) {
  py::class_<Trajectory>(m, "Trajectory", "A reference trajectory q_r(t).")
      .def_static(
          "of",
          [](const py::object& s) {
            return Trajectory{tool::load_trajectory(as_scenario(s).scenario)};
          },
          py::arg("scenario"), "The reference of a scenario (a built-in curve or its CSV file).")
      .def_static(
          "from_arrays",
          [](std::vector<double> t_s, std::vector<double> x_m, std::vector<double> y_m,
             std::vector<double> theta_rad) {
            return Trajectory{std::make_shared<trajectory::Sampled>(
                std::move(t_s), std::move(x_m), std::move(y_m), std::move(theta_rad), "arrays")};
          },
          py::arg("t_s"), py::arg("x_m"), py::arg("y_m"),
          py::arg("theta_rad") = std::vector<double>{},
          "A sampled reference: times [s] increasing, positions [m], headings [rad] (optional: "
          "from the direction of travel), interpolated as a trajectory CSV file is.")
      .def(
          "pose", [](const Trajectory& r, double t_s) { return array_of(r.reference->pose(t_s)); },
          py::arg("t_s"), "q_r(t) = (x [m], y [m], theta [rad])")
      .def(
          "window",
          [](const Trajectory& r, long first, double ts_s, std::size_t count) {
            py::array_t<double> a({count, std::size_t{3}});
            r.reference->sample_window(
                first, ts_s, std::span<Pose>(reinterpret_cast<Pose*>(a.mutable_data()), count));
            return a;
          },
          py::arg("first"), py::arg("ts_s"), py::arg("count"),
          "The (count, 3) array q_r((first + i) Ts), i = 0 .. count-1: a controller's "
          "reference_window at sample `first`.")
      .def_property_readonly(
          "lap_s", [](const Trajectory& r) { return r.reference->lap_s(); }, "one lap [s]")
      .def_property_readonly("name", [](const Trajectory& r) { return r.reference->name(); });

  py::class_<plant::Robot::Settings>(
      m, "PlantSettings",
      "The robot settings a plant factory is given for each plant of a run (the scenario's; the "
      "identification data's have no disturbance and no events): anpc.Plant(settings) is the "
      "catalogue robot of them.")
      .def(py::init([](const py::object& s) {
             const Scenario scenario = as_scenario(s);
             return sim::closed_loop_settings(scenario.scenario,
                                              *tool::load_trajectory(scenario.scenario))
                 .robot;
           }),
           py::arg("scenario"), "A scenario's robot settings, as its closed loop has them.")
      .def_property_readonly("mass_kg",
                             [](const plant::Robot::Settings& s) { return s.parameters.mass_kg; })
      .def_property_readonly(
          "inertia_kgm2", [](const plant::Robot::Settings& s) { return s.parameters.inertia_kgm2; })
      .def_property_readonly(
          "axle_length_m",
          [](const plant::Robot::Settings& s) { return s.parameters.axle_length_m; },
          "L, between the wheels [m]")
      .def_property_readonly(
          "wheel_radius_m",
          [](const plant::Robot::Settings& s) { return s.parameters.wheel_radius_m; }, "r [m]")
      .def_property_readonly(
          "torque_limits",
          [](const plant::Robot::Settings& s) {
            return py::make_tuple(s.limits.max_abs_right_Nm, s.limits.max_abs_left_Nm);
          },
          "the largest |torque| (right, left) [N m] (inf: none); apply() gets torques within them")
      .def(
          "disturbance",
          [](const plant::Robot::Settings& s, double t_s) {
            return array_of(s.disturbance.value(t_s));
          },
          py::arg("t_s"),
          "(d_v [m/s^2], d_omega [rad/s^2]) at t_s [s]: what the scenario adds to the robot's "
          "accelerations (zeros when it has none)")
      .def_property_readonly(
          "events",
          [](const plant::Robot::Settings& s) {
            py::list l;
            for (const auto& e : s.events) {
              l.append(py::make_tuple(e.time_s, e.parameters.mass_kg, e.parameters.inertia_kgm2,
                                      e.parameters.axle_length_m, e.parameters.wheel_radius_m));
            }
            return l;
          },
          "the parameter changes: (time_s, mass_kg, inertia_kgm2, axle_length_m, wheel_radius_m)")
      .def("__repr__", [](const plant::Robot::Settings& s) {
        return "<anpc.PlantSettings mass " + io::number_text(s.parameters.mass_kg) + " kg, " +
               std::to_string(s.events.size()) + " events" +
               (s.disturbance.empty() ? "" : ", disturbed") + ">";
      });

  py::class_<Plant>(m, "Plant",
                    "The simulated robot of a scenario (eqs. 4, 8, 9 with its disturbance, "
                    "limits, events and drivetrain), at rest at the scenario's initial pose; or "
                    "of a PlantSettings. It has the plant protocol's reset, apply, state and "
                    "substeps (docs/python.md).")
      .def(py::init([](const py::object& s) {
             if (py::isinstance<plant::Robot::Settings>(s)) {
               return Plant(s.cast<const plant::Robot::Settings&>());
             }
             return Plant(as_scenario(s));
           }),
           py::arg("scenario"))
      .def("reset", &Plant::reset, py::arg("pose") = py::none(), py::arg("t_s") = 0.0,
           py::arg("velocity") = py::none(),
           "At `pose` (x [m], y [m], theta [rad]; default the scenario's) at time t_s, at rest "
           "or at `velocity` (v [m/s], omega [rad/s]).")
      .def("step", &Plant::step, py::arg("torques"), py::arg("ts_s") = py::none(),
           "Holds `torques` (tau_R, tau_L) [N m] (saturated to the limits) over ts_s [s] "
           "(default the scenario's Ts); returns (pose, velocity): (x [m], y [m], theta [rad]) "
           "and (v [m/s], omega [rad/s]).")
      .def("apply", &Plant::apply, py::arg("torques"), py::arg("duration_s"),
           "Holds `torques` (tau_R, tau_L) [N m] over duration_s [s]; returns the torques "
           "applied, after saturation.")
      .def("state", &Plant::state,
           "The protocol's state: {'pose', 'velocity', 'wheel_speeds', 'wheel_angles', "
           "'substep_poses'} (the poses at the ends of the last step's substeps).")
      .def_property_readonly("substeps", &Plant::substeps,
                             "the poses a step gives within it (its integration panels)")
      .def_property_readonly("pose", &Plant::pose, "(x [m], y [m], theta [rad])")
      .def_property_readonly("velocity", &Plant::velocity, "(v [m/s], omega [rad/s])")
      .def_property_readonly(
          "wheel_angles", &Plant::wheel_angles,
          "(right, left) wheel rotation since the run began [rad], what an encoder counts")
      .def_property_readonly("applied_torques", &Plant::applied,
                             "the torques the last step applied, after saturation [N m]")
      .def_property_readonly(
          "time_s", [](const Plant& p) { return p.robot().time_s(); }, "[s]")
      .def_property_readonly("sample_time_s", &Plant::sample_time_s,
                             "Ts [s] (None for a plant of PlantSettings)");

  m.def(
      "_time_plant",
      [](const py::object& plant, const py::object& scenario, int samples) {
        const Scenario s = as_scenario(scenario);
        const plant::EngineSettings engine = python_engine(plant);
        std::unique_ptr<plant::Plant> p = plant::make_plant(s.scenario.robot, engine);
        std::vector<Pose> substeps(static_cast<std::size_t>(p->substeps_per_sample()));
        const double ts = s.scenario.sample_time_s;
        py::gil_scoped_release release;  // as in a run
        p->reset({});
        const auto start = std::chrono::steady_clock::now();
        for (int k = 0; k < samples; ++k) {
          (void)p->step(Torques(0.01, 0.02), ts, substeps);
          (void)p->state();
        }
        const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
        return elapsed.count() / std::max(samples, 1);
      },
      py::arg("plant"), py::arg("scenario"), py::arg("samples"),
      "The mean wall time [s] of a sample of `plant` (a protocol object or factory) driven from "
      "C++ as a run drives it, the GIL released: what it adds to the plant's own apply() and "
      "state() is the protocol's cost (docs/python.md).");

  py::class_<Sensor>(m, "Sensor", "The scenario's sensor: pose (noise, delay, dropouts), encoders.")
      .def(py::init([](const py::object& s) { return Sensor(as_scenario(s)); }),
           py::arg("scenario"))
      .def("reset", &Sensor::reset, py::arg("state"), py::kw_only(),
           py::arg("wheel_angles") = py::none(),
           "Starts over from a state: an anpc.Plant, or a pose with wheel_angles, as measure.")
      .def("measure", &Sensor::measure, py::arg("state"), py::arg("since_last_s"), py::kw_only(),
           py::arg("wheel_angles") = py::none(),
           "(pose, wheel_speeds): the measured pose (x [m], y [m], theta [rad]; non-finite when "
           "lost) and the encoders' (right, left) mean speeds [rad/s] over the last "
           "since_last_s [s], or None without encoders. state: an anpc.Plant, a plant "
           "protocol's state() dict, or any plant's true pose (x, y, theta) with wheel_angles "
           "(right, left) [rad] for the encoders.");

  py::class_<Controller>(m, "Controller",
                         "A controller of a scenario: anpc (the predictive controller) or a "
                         "baseline, trained as anpc.track trains it unless given its models.")
      .def(py::init([](const py::object& s, const py::object& controller, const py::object& horizon,
                       const py::object& identifier, const py::object& feedforward,
                       const py::dict& options, const py::object& plant) {
             Scenario scenario = as_scenario(s);
             use_plant(scenario, plant);
             return std::make_unique<Controller>(scenario, controller, horizon, identifier,
                                                 feedforward, options);
           }),
           py::arg("scenario"), py::arg("controller") = py::none(), py::arg("horizon") = py::none(),
           py::kw_only(), py::arg("model") = py::none(), py::arg("feedforward_model") = py::none(),
           py::arg("options") = py::dict(), py::arg("plant") = py::none(),
           "Arguments as anpc.track's (`plant`: the plant the networks are trained on). Reset to "
           "the scenario's initial pose.")
      .def("reset", &Controller::reset, py::arg("pose"), "For a run from `pose` at rest.")
      .def("step", &Controller::step, py::arg("measurement"), py::arg("reference_window"),
           py::kw_only(), py::arg("t_s") = 0.0, py::arg("last_applied") = py::none(),
           py::arg("wheel_speeds") = py::none(),
           "One control step: measurement (x [m], y [m], theta [rad]), reference_window a "
           "(horizon + 1, 3) float64 array of q_r(t_k + i Ts) (read in place, not copied), t_s "
           "the time [s], last_applied the torques applied over the previous sample [N m], "
           "wheel_speeds the encoders' (right, left) [rad/s] if any. Returns (torques, status): "
           "(tau_R, tau_L) [N m] to hold over the next sample and an anpc.Status.")
      .def("_time_steps", &Controller::time_steps, py::arg("measurement"),
           py::arg("reference_window"), py::arg("t_s"), py::arg("count"),
           "The mean wall time [s] of `count` steps run in C++ on these inputs (for the "
           "measurement of the binding's overhead in docs/python.md).")
      .def_property_readonly("horizon", &Controller::horizon,
                             "future reference samples a step needs beyond the present one")
      .def_property_readonly("name", &Controller::name)
      .def_property_readonly(
          "estimated_pose", [](const Controller& c) { return array_of(c.last().estimated_pose); },
          "the last step's estimate of the pose")
      .def_property_readonly(
          "iterations", [](const Controller& c) { return c.last().iterations; },
          "the last step's optimiser iterations")
      .def_property_readonly(
          "cost", [](const Controller& c) { return c.last().cost; }, "the last step's objective");

  py::class_<Estimator>(m, "Estimator",
                        "The scenario's state estimator (the EKF when the sensor is not ideal, "
                        "else the measured pose; the scenario's estimator: section) on the "
                        "predictor of its anpc controller, as the controller runs it before it "
                        "optimises. Reset to the scenario's initial pose.")
      .def(py::init([](const py::object& s, const py::object& predictor,
                       const py::object& identifier, const py::dict& options) {
             return std::make_unique<Estimator>(as_scenario(s), predictor, identifier, options);
           }),
           py::arg("scenario"), py::arg("predictor") = py::none(), py::kw_only(),
           py::arg("model") = py::none(), py::arg("options") = py::dict(),
           "predictor: 'neural' (the identifier: `model`, else trained as anpc.track trains "
           "it) or 'nominal' (the physics); default the scenario's. options: keys of the "
           "controller: section, as anpc.track's.")
      .def("reset", &Estimator::reset, py::arg("pose"),
           "Starts over at `pose` (x [m], y [m], theta [rad]) at rest.")
      .def("update", &Estimator::update, py::arg("measurement"),
           py::arg("last_applied") = py::none(), py::kw_only(),
           py::arg("wheel_speeds") = py::none(),
           "One sample: the measured pose (x [m], y [m], theta [rad]; non-finite when lost), "
           "the torques applied over the sample that ended (tau_R, tau_L) [N m] (zero at the "
           "first sample) and the encoders' (right, left) mean speeds [rad/s] if any. Returns "
           "an anpc.Status: Ok, InvalidInput (the pose was lost: predicted without it) or "
           "NonFinite (restarted from the measurement).")
      .def_property_readonly(
          "pose", [](const Estimator& e) { return array_of(e.get().pose()); },
          "the estimate of the present pose (x [m], y [m], theta [rad])")
      .def_property_readonly(
          "state", [](const Estimator& e) { return array_of(e.get().state()); },
          "the predictor's present state z(k), the pose first (with the nominal model: x [m], "
          "y [m], theta [rad], v [m/s], omega [rad/s])")
      .def_property_readonly(
          "covariance",
          [](const Estimator& e) {
            const Eigen::MatrixXd& p = e.get().covariance();
            py::array_t<double> a({p.rows(), p.cols()});
            for (Eigen::Index i = 0; i < p.rows(); ++i)
              for (Eigen::Index j = 0; j < p.cols(); ++j) a.mutable_at(i, j) = p(i, j);
            return a;
          },
          "the filter's covariance of its (delayed) state; zeros without a filter")
      .def_property_readonly(
          "kind",
          [](const Estimator& e) { return std::string(to_string(e.get().settings().kind)); },
          "'ekf' or 'none'")
      .def_property_readonly(
          "identifier", [](const Estimator& e) { return optional_object(e.models().identifier); },
          "the IdentifierModel it predicts through, or None");
}

}  // namespace anpc::python
