"""A plant of one's own through the protocol (reset, apply, state): the catalogue robot wrapped
as a Python plant gives the tool's numbers to the last digit; a plant written in numpy gets the
scenario's torque limits and sensor; compare and study drive it; its errors reach the caller.
And the pieces a user assembles a run of their own from: anpc.metrics, IdentifierModel.train's
report and check, FeedforwardModel.train."""

import json
import math

import numpy as np
import pytest
from conftest import WALL_CLOCK, read_json

import anpc


class Wrapped:
    """The catalogue robot of the settings a run gives its factory, through the protocol only."""

    def __init__(self, settings):
        self.robot = anpc.Plant(settings)
        self.substeps = self.robot.substeps

    def reset(self, pose, velocity=None, t_s=0.0):
        self.robot.reset(pose, t_s, velocity)

    def apply(self, torques, duration_s):
        return self.robot.apply(torques, duration_s)

    def state(self):
        return self.robot.state()


class PoseOnly(Wrapped):
    """The same robot seen as a plant that gives its pose alone and resets only at rest."""

    def __init__(self, settings):
        super().__init__(settings)
        self.substeps = 1

    def reset(self, pose):
        self.robot.reset(pose)

    def state(self):
        return tuple(self.robot.pose)


class Unicycle:
    """A kinematic robot in numpy (it follows the torques' sum and difference as speeds), which
    records every torque it was given."""

    def __init__(self):
        self.pose = np.zeros(3)
        self.given = []

    def reset(self, pose):
        self.pose = np.array(pose, dtype=float)

    def apply(self, torques, duration_s):
        self.given.append(np.array(torques))
        v, w = 5.0 * (torques[0] + torques[1]), 20.0 * (torques[1] - torques[0])
        self.pose += duration_s * np.array([v * math.cos(self.pose[2]),
                                            v * math.sin(self.pose[2]), w])

    def state(self):
        return self.pose


def without_times(metrics):
    return {k: v for k, v in metrics.items() if k != "compute_time_us"}


def assert_same_run(a, b):
    assert without_times(a.metrics) == without_times(b.metrics)
    for column, values in a.trajectory.items():
        if column != "compute_us":
            np.testing.assert_array_equal(values, b.trajectory[column], err_msg=column)


@pytest.mark.parametrize("case,changes", [
    ("lemniscate", {}),
    # The encoders, a noisy pose one sample late and torque limits on the way to the plant.
    ("square", {"sensor": {"noise_std_position_m": 0.005, "noise_std_heading_rad": 0.01,
                           "delay_samples": 1, "encoders": {"counts_per_revolution": 1024}},
                "torque_limits": {"right_Nm": 0.05, "left_Nm": 0.05}}),
])
def test_the_catalogue_as_a_python_plant_gives_tracks_numbers(case, changes):
    d = anpc.Scenario.from_yaml(case).to_dict()
    d.update(changes)
    scenario = anpc.Scenario.from_dict(d)
    own = anpc.track(scenario, horizon=5, plant=Wrapped)
    assert_same_run(anpc.track(scenario, horizon=5), own)
    assert own.metrics["tracking_lost"] is None


def test_identify_and_simulate_through_the_protocol():
    def numbers(metrics):
        return {k: v for k, v in metrics.items() if k != "training_seconds"}

    assert numbers(anpc.identify(plant=Wrapped).metrics) == numbers(anpc.identify().metrics)
    # A plant that resets only at rest cannot be differentiated at the data's states.
    at_rest = anpc.identify(plant=PoseOnly).metrics
    assert all(math.isnan(v) for v in at_rest["jacobian_error"].values())
    for a, b in zip(anpc.simulate(plant=Wrapped).trajectory.values(),
                    anpc.simulate().trajectory.values()):
        np.testing.assert_array_equal(a, b)


def test_a_pose_only_plant_gets_its_velocity_from_its_poses():
    own = anpc.track("lemniscate", controller="kanayama", plant=PoseOnly).metrics
    tool = anpc.track("lemniscate", controller="kanayama").metrics
    # The velocity of the chord between samples, not the instant's: close, not equal.
    assert own["peak_speed_mps"] == pytest.approx(tool["peak_speed_mps"], rel=0.05)
    assert own["rms_after_transient"]["y"] == pytest.approx(tool["rms_after_transient"]["y"],
                                                            rel=0.2)


def test_a_numpy_plant_gets_the_scenarios_torque_limits_and_sensor():
    d = anpc.Scenario.from_yaml("lemniscate").to_dict()
    d["torque_limits"] = {"right_Nm": 0.01, "left_Nm": 0.01}
    d["sensor"] = dict(d["sensor"], noise_std_position_m=0.01)
    plant = Unicycle()
    r = anpc.track(anpc.Scenario.from_dict(d), controller="kanayama", plant=plant)
    given = np.abs(np.array(plant.given))
    assert given.max() <= 0.01 and given.max() == pytest.approx(0.01)
    assert r.metrics["max_abs_torque"]["right"] <= 0.01
    t = r.trajectory
    noise = np.hypot(t["x_measured"] - t["x"], t["y_measured"] - t["y"])
    assert 0.005 < np.sqrt(np.mean(noise ** 2)) / math.sqrt(2) < 0.02


def test_compare_and_study_drive_the_plant(tmp_path):
    own = anpc.compare(["lemniscate"], plant=Wrapped)
    tool = anpc.compare(["lemniscate"])
    def numbers(row):  # the wall time apart; NaN (not lost) as None
        return {k: None if isinstance(v, float) and math.isnan(v) else v
                for k, v in row.items() if k not in WALL_CLOCK}

    assert [numbers(row) for row in own.rows] == [numbers(row) for row in tool.rows]
    suite = tmp_path / "suite.yaml"
    suite.write_text("name: own\nseeds: [1, 2]\ncontrollers: [kanayama, linear-mpc]\n"
                     "variations:\n  - name: base\n  - name: heavy\n"
                     "    scenario: {plant: {mass_kg: 1.3}}\n")
    masses = []

    def factory(settings):
        masses.append(settings.mass_kg)
        return Wrapped(settings)

    own = anpc.study(suite, plant=factory)
    tool = anpc.study(suite)
    assert [row["median_position_rms_after_m"] for row in own.summary] == \
        [row["median_position_rms_after_m"] for row in tool.summary]
    assert set(masses) == {0.65, 1.3}  # each variation's robot settings reach the factory


def test_a_plants_errors_reach_the_caller():
    class Failing(Unicycle):
        def apply(self, torques, duration_s):
            if len(self.given) > 20:
                raise RuntimeError("motor driver offline")
            super().apply(torques, duration_s)

    with pytest.raises(RuntimeError, match="motor driver offline"):
        anpc.track("lemniscate", controller="kanayama", plant=Failing())
    with pytest.raises(TypeError, match=r"expected an object with reset\(pose\), apply"):
        anpc.track("lemniscate", plant=object())
    with pytest.raises(TypeError, match="the factory's result has no reset, apply and state"):
        anpc.simulate(plant=lambda settings: 3)

    class Short(Unicycle):
        def state(self):
            return self.pose[:2]

    with pytest.raises(ValueError, match=r"plant.state\(\) \(the pose x, y, theta, or a dict\): "
                                         "expected 3 numbers, got 2"):
        anpc.simulate(plant=Short())

    class Misspelt(Unicycle):
        def state(self):
            return {"pose": self.pose, "velocty": (0.0, 0.0)}

    with pytest.raises(ValueError, match="unknown key 'velocty'; expected pose, velocity"):
        anpc.simulate(plant=Misspelt())

    class ListOfPoses(Unicycle):  # substep poses as a list of triples
        substeps = 2

        def state(self):
            return {"pose": self.pose, "substep_poses": [tuple(self.pose), list(self.pose)]}

    assert anpc.simulate(plant=ListOfPoses()).trajectory["x"].size > 0

    class NoSubsteps(Unicycle):
        substeps = 4

    with pytest.raises(ValueError, match="substeps = 4, so its state needs 'substep_poses'"):
        anpc.simulate(plant=NoSubsteps())


def test_metrics_of_arrays_are_tracks():
    r = anpc.track("lemniscate", controller="kanayama")
    m = anpc.metrics(r.trajectory, "lemniscate")
    assert m == {k: r.metrics[k] for k in m}
    # The least a log has: what is not recorded is None, not zero.
    least = {k: r.trajectory[k] for k in ("t", "x_r", "y_r", "theta_r", "x", "y", "theta",
                                          "tau_r", "tau_l")}
    m = anpc.metrics(least)
    assert m["rms_after_transient"] == r.metrics["rms_after_transient"]
    assert m["compute_time_us"] is None and m["max_position_error_between_samples"] is None
    # The loss test of the closed loop: 2 m off from 30 s on.
    least["x"] = least["x"] + np.where(least["t"] >= 30.0, 2.0, 0.0)
    m = anpc.metrics(least)
    assert m["tracking_lost_at_s"] == 30.0 and m["tracking_lost_reason"] == "position_error"
    assert m["samples"] == 61
    with pytest.raises(ValueError, match="expected a column 'tau_l'"):
        anpc.metrics({k: v for k, v in least.items() if k != "tau_l"})
    with pytest.raises(ValueError, match=r"trajectory\['x'\]: expected 101 values"):
        anpc.metrics(dict(least, x=least["x"][:-1]))


def test_training_pieces_give_tracks_networks():
    data = anpc.identification_data("lemniscate", plant=Wrapped)
    t, v = data["training"], data["validation"]
    result = anpc.IdentifierModel.train(t["torques"], t["poses"], t["sample_time_s"],
                                        v["torques"], v["poses"], seed=1)
    check = result.metrics["check"]
    assert check["usable"] and check["steps"] == 5 and result.metrics["warnings"] == []
    assert result.identifier.check(v["torques"], v["poses"], v["sample_time_s"]) == \
        dict(check, warning=None)
    feedforward = anpc.FeedforwardModel.train(result.identifier, seed=1)
    tracked = anpc.track("lemniscate", horizon=5)
    again = anpc.track("lemniscate", horizon=5, model=result.identifier,
                       feedforward_model=feedforward)
    assert_same_run(tracked, again)
    # Poses that the torques do not explain warn, as `anpc identify` does.
    rng = np.random.default_rng(1)
    noise = np.cumsum(rng.normal(0.0, 0.05, v["poses"].shape), axis=0)
    with pytest.warns(UserWarning, match="too poor to control with"):
        poor = anpc.IdentifierModel.train(t["torques"], t["poses"], t["sample_time_s"],
                                          v["torques"], noise)
    assert not poor.metrics["check"]["usable"] and len(poor.metrics["warnings"]) == 1


def test_a_run_on_ones_own_plant_saves_the_tools_folder(tmp_path):
    r = anpc.track("lemniscate", controller="kanayama", plant=Unicycle())
    folder = tmp_path / "run"
    r.save(folder)
    assert read_json(folder / "metrics.json") == json.loads(json.dumps(r.metrics))
    assert (folder / "report.html").stat().st_size > 0 and list(folder.glob("figures/*.svg"))
    record = read_json(folder / "run.json")
    assert record["arguments"] == ["python", "anpc.track"]
    assert (record["lost"] or {}).get("t_s") == r.metrics["tracking_lost_at_s"]
    # Its scenario names the plant as code, which a file cannot give.
    with pytest.raises(ValueError, match="plant.engine': custom is a plant of one's own code"):
        anpc.Scenario.from_yaml(str(folder / "scenario.yaml"))
    r.save(folder, plots=False)
    assert not (folder / "report.html").exists()  # what the run does not write is not left
