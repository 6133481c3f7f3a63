"""Bad inputs raise the exceptions, with the messages, the command-line tool gives; a bad
measurement is a status, not an exception."""

import math

import numpy as np
import pytest

import anpc


def test_a_bad_scenario_key_names_the_key():
    with pytest.raises(ValueError, match=r"^scenario dict: key 'plant\.masss': unknown key") as e:
        anpc.Scenario.from_dict({"plant": {"masss": 1.0}})
    assert "line" not in str(e.value)  # a dict has no lines to point to
    with pytest.raises(ValueError, match=r"key 'sample_time_s'"):
        anpc.Scenario.from_dict({"sample_time_s": -1.0})
    with pytest.raises(anpc.InputError, match=r"key 'controller\.horizon'"):
        anpc.Scenario.from_dict({"controller": {"horizon": 51}})
    with pytest.raises(TypeError, match=r"key 'seed'"):
        anpc.Scenario.from_dict({"seed": object()})


def test_a_missing_file_names_the_file(tmp_path):
    missing = str(tmp_path / "missing.yaml")
    with pytest.raises(ValueError, match="missing.yaml"):
        anpc.Scenario.from_yaml(missing)


def test_bad_track_arguments_name_the_key():
    with pytest.raises(ValueError, match=r"^anpc.track: key 'horizon': expected an integer in "
                                         r"\[0, 50\], got 51$"):
        anpc.track("lemniscate", horizon=51)
    with pytest.raises(ValueError, match=r"key 'kind': expected one of: anpc, kanayama"):
        anpc.track("lemniscate", controller="pid")
    with pytest.raises(ValueError, match=r"key 'qq': unknown key"):
        anpc.track("lemniscate", qq=1.0)
    with pytest.raises(ValueError, match="seed"):
        anpc.track("lemniscate", seed=-1)


def test_to_dict_reads_back_as_the_same_scenario(source_dir):
    for name in ("lemniscate", str(source_dir / "configs" / "square.yaml")):
        scenario = anpc.Scenario.from_yaml(name)
        d = scenario.to_dict()
        assert anpc.Scenario.from_dict(d).to_dict() == d
        assert d["controller"]["kind"] == "anpc"
        assert math.isinf(d["torque_limits"]["right_Nm"]) or d["torque_limits"]["right_Nm"] > 0


@pytest.fixture(scope="module")
def nominal():
    # The nominal predictor and model-inverse feedforward: a controller without training.
    scenario = anpc.Scenario.from_yaml("lemniscate")
    return scenario, anpc.PredictiveController(scenario, horizon=2, predictor="nominal",
                                               feedforward="model-inverse")


def test_bad_step_inputs_raise(nominal):
    scenario, controller = nominal
    window = anpc.Trajectory.of(scenario).window(0, 0.5, controller.horizon + 1)
    with pytest.raises(ValueError, match=r"reference_window: expected an array of shape \(n, 3\)"):
        controller.step([0.75, -0.25, 1.57], window[:1])
    with pytest.raises(ValueError, match="measurement: expected 3 numbers"):
        controller.step([0.75, -0.25], window)
    with pytest.raises(ValueError, match="torques: expected 2 numbers"):
        anpc.Plant(scenario).step([0.0, 0.0, 0.0])


def test_a_lost_measurement_is_a_status(nominal):
    scenario, controller = nominal
    window = anpc.Trajectory.of(scenario).window(0, 0.5, controller.horizon + 1)
    tau, status = controller.step([math.nan, math.nan, math.nan], window, t_s=0.0)
    assert status == anpc.Status.InvalidInput
    assert np.all(np.isfinite(tau))
    tau, status = controller.step([0.75, -0.25, math.pi / 2], window, t_s=0.0)
    assert status in (anpc.Status.Ok, anpc.Status.MaxIterations)
    assert tau.shape == (2,)
