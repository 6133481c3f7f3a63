#pragma once
// A plant written in Python (docs/python.md, "A plant of your own"): any object with
// reset(pose), apply(torques, duration_s) and state(), which the library drives as a
// plant::Plant through Engine::Custom: the closed loop, the identification data and its checks,
// the open-loop run. The scenario's torque limits act on the torques before apply() sees them,
// and its sensor measures what state() gives.

#include <pybind11/pybind11.h>

#include "anpc/plant/mujoco_plant.hpp"

namespace anpc::python {

/// The engine whose plants are `plant`: an object with reset, apply and state (every plant of a
/// run is that object, reset), or a callable that makes one from the run's robot settings (an
/// anpc.PlantSettings: the scenario's parameters, disturbance, limits and events, without the
/// disturbance and events for the identification data). Throws py::type_error naming what
/// `plant` lacks. Needs the GIL.
[[nodiscard]] plant::EngineSettings python_engine(const pybind11::object& plant);

}  // namespace anpc::python
