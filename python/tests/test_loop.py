"""A closed loop written in Python over Plant, Sensor, Trajectory and PredictiveController gives
the trajectory of the library's closed loop (sim::run_closed_loop, which anpc.track runs)."""

import math

import numpy as np
import pytest

import anpc


@pytest.mark.parametrize("case,horizon", [("lemniscate", 5), ("square", 1)])
def test_python_loop_equals_the_closed_loop(case, horizon):
    scenario = anpc.Scenario.from_yaml(case)
    result = anpc.track(scenario, horizon=horizon)
    controller = anpc.PredictiveController(scenario, horizon=horizon,
                                           model=result.identifier,
                                           feedforward_model=result.feedforward)
    plant, sensor, reference = anpc.Plant(scenario), anpc.Sensor(scenario), anpc.Trajectory.of(scenario)
    sensor.reset(plant)
    ts = plant.sample_time_s
    samples = len(result.trajectory["t"])
    poses, torques, statuses = [], [], []
    last = np.zeros(2)
    for k in range(samples):
        poses.append(plant.pose)
        measured, wheel_speeds = sensor.measure(plant, 0.0 if k == 0 else ts)
        window = reference.window(k, ts, controller.horizon + 1)
        tau, status = controller.step(measured, window, t_s=k * ts, last_applied=last,
                                      wheel_speeds=wheel_speeds)
        statuses.append(status)
        if k + 1 < samples:
            plant.step(tau)
            last = plant.applied_torques
            torques.append(last)
    poses, torques = np.array(poses), np.array(torques)
    run = result.trajectory
    np.testing.assert_array_equal(poses, np.column_stack([run["x"], run["y"], run["theta"]]))
    np.testing.assert_array_equal(torques, np.column_stack([run["tau_r"], run["tau_l"]])[:-1])
    assert [int(s) for s in statuses] == run["status"].astype(int).tolist()


def test_plant_runs_straight_under_equal_torques():
    # Without the disturbance, equal torques tau give v_dot = 2 tau / (M r) (eq. 8): from rest,
    # x = a t^2 / 2 and the heading does not move.
    scenario = anpc.Scenario.from_dict({"disturbance": "none", "initial_pose": [0.0, 0.0, 0.0]})
    plant = anpc.Plant(scenario)
    tau = 0.01
    a = 2 * tau / (0.65 * 0.033)
    for _ in range(4):
        pose, velocity = plant.step([tau, tau])
    t = 4 * plant.sample_time_s
    assert pose[0] == pytest.approx(a * t * t / 2, rel=1e-12)
    assert pose[1] == 0.0 and pose[2] == 0.0
    assert velocity[0] == pytest.approx(a * t, rel=1e-12) and velocity[1] == 0.0
    assert plant.time_s == pytest.approx(t)


def test_trajectory_from_arrays_interpolates_its_samples():
    t = np.linspace(0.0, 10.0, 11)
    line = anpc.Trajectory.from_arrays(t, 0.1 * t, np.zeros_like(t))
    assert line.lap_s == 10.0
    np.testing.assert_allclose(line.pose(2.5), [0.25, 0.0, 0.0], atol=1e-12)
    window = line.window(1, 0.5, 3)
    assert window.shape == (3, 3)
    np.testing.assert_allclose(window[:, 0], [0.05, 0.10, 0.15], atol=1e-12)
    assert math.isfinite(line.pose(20.0)[0])


@pytest.mark.parametrize("sensor,predictor,options", [
    # The EKF on the nominal model, the pose noisy and one sample late, with encoders.
    ({"noise_std_position_m": 0.005, "noise_std_heading_rad": 0.01, "delay_samples": 1,
      "encoders": {"counts_per_revolution": 1024}}, "nominal",
     {"feedforward": "model-inverse"}),
    # The measured pose itself (an ideal sensor) through the identifier, not adapting.
    ({}, "neural", {"adapt": False}),
])
def test_python_loop_with_the_estimator_equals_the_closed_loop(sensor, predictor, options):
    d = anpc.Scenario.from_yaml("square").to_dict()
    d["sensor"] = dict(d["sensor"], **sensor)
    d["duration_s"] = 20.0
    scenario = anpc.Scenario.from_dict(d)
    result = anpc.track(scenario, horizon=2, predictor=predictor, **options)
    controller = anpc.PredictiveController(scenario, horizon=2, predictor=predictor,
                                           model=result.identifier,
                                           feedforward_model=result.feedforward, **options)
    estimator = anpc.Estimator(scenario, predictor, model=result.identifier, **options)
    assert estimator.kind == ("ekf" if sensor else "none")
    plant, sensor_, reference = anpc.Plant(scenario), anpc.Sensor(scenario), anpc.Trajectory.of(scenario)
    sensor_.reset(plant)
    ts = plant.sample_time_s
    samples = len(result.trajectory["t"])
    estimates, poses, last = [], [], np.zeros(2)
    for k in range(samples):
        poses.append(plant.pose)
        measured, wheel_speeds = sensor_.measure(plant, 0.0 if k == 0 else ts)
        assert (wheel_speeds is not None) == ("encoders" in sensor)
        estimator.update(measured, last, wheel_speeds=wheel_speeds)
        estimates.append(estimator.pose)
        tau, _ = controller.step(measured, reference.window(k, ts, controller.horizon + 1),
                                 t_s=k * ts, last_applied=last, wheel_speeds=wheel_speeds)
        # The controller's own estimate is the estimator's, to the bit.
        np.testing.assert_array_equal(controller.estimated_pose, estimator.pose)
        if k + 1 < samples:
            plant.step(tau)
            last = plant.applied_torques
    run = result.trajectory
    np.testing.assert_array_equal(np.array(poses), np.column_stack([run["x"], run["y"], run["theta"]]))
    np.testing.assert_array_equal(
        np.array(estimates),
        np.column_stack([run["x_estimated"], run["y_estimated"], run["theta_estimated"]]))
    assert estimator.covariance.shape == (len(estimator.state), len(estimator.state))


def test_estimator_predicts_through_a_lost_pose():
    d = anpc.Scenario.from_yaml("lemniscate").to_dict()
    d["sensor"] = dict(d["sensor"], noise_std_position_m=0.01)
    estimator = anpc.Estimator(anpc.Scenario.from_dict(d), "nominal")
    start = estimator.pose
    assert estimator.update(start, [0.0, 0.0]) == anpc.Status.Ok
    assert estimator.update([math.nan] * 3, [0.0, 0.0]) == anpc.Status.InvalidInput
    assert np.isfinite(estimator.pose).all()
    with pytest.raises(ValueError, match="predictor"):
        anpc.Estimator("lemniscate", "oracle")


def test_the_sensor_measures_any_plants_state_as_an_anpc_plant():
    # A pose and wheel angles from outside give what the sensor gives of an anpc.Plant, draw for
    # draw: noise, delay and encoders apply to any plant.
    d = anpc.Scenario.from_yaml("lemniscate").to_dict()
    d["sensor"] = {"noise_std_position_m": 0.01, "delay_samples": 1,
                   "encoders": {"noise_std_radps": 0.05}}
    scenario = anpc.Scenario.from_dict(d)
    plant = anpc.Plant(scenario)
    of_plant, of_state = anpc.Sensor(scenario), anpc.Sensor(scenario)
    of_plant.reset(plant)
    of_state.reset(plant.pose, wheel_angles=plant.wheel_angles)
    for k in range(20):
        a = of_plant.measure(plant, 0.0 if k == 0 else plant.sample_time_s)
        b = of_state.measure(plant.pose, 0.0 if k == 0 else plant.sample_time_s,
                             wheel_angles=plant.wheel_angles)
        np.testing.assert_array_equal(a[0], b[0])
        np.testing.assert_array_equal(a[1], b[1])
        plant.step([0.02, 0.03])
    with pytest.raises(ValueError, match="the sensor has encoders: give wheel_angles"):
        of_state.measure(plant.pose, plant.sample_time_s)
