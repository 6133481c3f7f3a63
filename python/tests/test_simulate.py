"""anpc.simulate gives `anpc simulate`'s simulation.csv to the last digit, under the PRBS and
under a torque schedule given as a file or as an array; bad schedules raise ValueError."""

import numpy as np
import pytest
from conftest import read_csv

import anpc


def columns_of(path):
    header, rows = read_csv(path)
    return {name: np.array([float(r[i]) for r in rows]) for i, name in enumerate(header)}


def assert_same(result, path):
    expected = columns_of(path)
    assert list(result.trajectory) == list(expected)
    for name, column in expected.items():
        np.testing.assert_array_equal(result.trajectory[name], column, err_msg=name)


def test_prbs_equals_the_tool(cli_run):
    out = cli_run("simulate", "--scenario", "square", "--prbs", "--seed", "4", "--duration", "30")
    result = anpc.simulate("square", seed=4, duration_s=30.0)
    assert_same(result, out / "simulation.csv")
    assert result.scenario.to_dict()["duration_s"] == 30.0


def test_a_torque_schedule_as_a_file_or_an_array_equals_the_tool(cli_run, tmp_path):
    schedule = np.array([[0.0, 0.02, 0.01], [2.0, -0.01, 0.03], [5.5, 0.0, 0.0], [8.0, 0.01, 0.01]])
    path = tmp_path / "torques.csv"
    path.write_text("t,tau_r,tau_l\n" + "".join(f"{t!r},{a!r},{b!r}\n" for t, a, b in schedule))
    out = cli_run("simulate", "--torques", str(path))
    assert_same(anpc.simulate(torques=str(path)), out / "simulation.csv")
    assert_same(anpc.simulate(torques=schedule), out / "simulation.csv")
    assert anpc.simulate(torques=schedule).trajectory["t"][-1] == 8.0


@pytest.mark.parametrize("torques,message", [
    (np.zeros((3, 2)), "shape"),
    (np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 1.0]]), "t must increase"),
    (np.array([[0.0, np.nan, 0.0]]), "finite"),
])
def test_bad_schedules_raise(torques, message):
    with pytest.raises(ValueError, match=message):
        anpc.simulate(torques=torques)


def test_bad_duration_and_seed_raise():
    with pytest.raises(ValueError, match="duration_s"):
        anpc.simulate(duration_s=-1.0)
    with pytest.raises(ValueError, match="seed"):
        anpc.simulate(seed=-2)
