"""anpc.track of a MuJoCo scenario (docs/mujoco.md) gives the numbers of `anpc track`: the robot
file named in the scenario, resolved relative to it, driven in MuJoCo."""

import csv

import pytest
from conftest import read_json, without_timings

import anpc

FAST = ("--predictor", "nominal", "--feedforward", "model-inverse")


@pytest.mark.parametrize("case", ["lemniscate", "square"])
def test_track_of_a_mujoco_scenario_equals_the_tool(case, source_dir, cli_track):
    config = str(source_dir / "configs" / "mujoco" / f"{case}.yaml")
    out = cli_track("--scenario", config, *FAST)
    result = anpc.track(config, predictor="nominal", feedforward="model-inverse")
    assert without_timings(result.metrics) == without_timings(read_json(out / "metrics.json"))
    assert result.metrics["wheel_slip_samples"] == 0
    with open(out / "trajectory.csv") as f:
        rows = list(csv.DictReader(f))
    for column in ("x", "y", "theta", "tau_r", "tau_l", "slip_speed"):
        assert result.trajectory[column].tolist() == [float(r[column]) for r in rows], column
