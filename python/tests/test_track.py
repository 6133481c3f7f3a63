"""anpc.track gives the numbers of `anpc track`: metrics.json and trajectory.csv, to the last
digit, for the paper's four cases."""

import csv

import numpy as np
import pytest
from conftest import read_json, without_timings

import anpc

CASES = [("lemniscate", 1), ("lemniscate", 5), ("square", 1), ("square", 5)]


@pytest.mark.parametrize("case,horizon", CASES)
def test_track_equals_the_tool(case, horizon, source_dir, cli_track):
    config = str(source_dir / "configs" / f"{case}.yaml")
    out = cli_track("--scenario", config, "--horizon", str(horizon))
    result = anpc.track(anpc.Scenario.from_yaml(config), horizon=horizon)

    assert without_timings(result.metrics) == without_timings(read_json(out / "metrics.json"))
    assert set(result.metrics["compute_time_us"]) == {"median", "p99", "max"}

    with open(out / "trajectory.csv") as f:
        rows = list(csv.DictReader(f))
    assert list(result.trajectory) == list(rows[0])
    for column, values in result.trajectory.items():
        assert isinstance(values, np.ndarray) and values.shape == (len(rows),)
        if column == "compute_us":
            continue
        # The file writes the shortest text that reads back as the double: equal, not close.
        assert values.tolist() == [float(r[column]) for r in rows], column


def test_track_takes_a_name_a_seed_and_options(source_dir):
    by_name = anpc.track("lemniscate", horizon=1, controller="kanayama", seed=7)
    assert by_name.metrics["seed"] == 7
    assert by_name.metrics["controller"]["kind"] == "kanayama"
    assert by_name.identifier is None and by_name.feedforward is None
    weighted = anpc.track("lemniscate", controller="kanayama", seed=7, kanayama={"k_x_per_s": 1.0})
    assert weighted.metrics["controller"]["kanayama"]["k_x_per_s"] == 1.0
    assert weighted.metrics["mse"] != by_name.metrics["mse"]


def test_track_reuses_given_models():
    first = anpc.track("square", horizon=1)
    again = anpc.track("square", horizon=1, model=first.identifier,
                       feedforward_model=first.feedforward)
    assert without_timings(again.metrics) == without_timings(first.metrics)


def test_a_horizon_shorter_than_the_settling_time_warns():
    # Five steps of 0.05 s: 0.25 s, under the 0.5 s the recipe takes at least (docs/control.md).
    s = anpc.Scenario.from_dict({"sample_time_s": 0.05, "duration_s": 12})
    with pytest.warns(UserWarning, match=r"the horizon is 0\.25 s \(5 steps of 0\.05 s\)"):
        result = anpc.track(s, horizon=5, prediction_step_s=0.05)
    assert len(result.metrics["warnings"]) == 1
    # The defaults at that rate: a horizon of 2.5 s on steps of 0.2 s, and no warning.
    default = anpc.track(s)
    assert default.metrics["warnings"] == []
    assert default.metrics["controller"]["prediction_step_s"] == pytest.approx(0.2)
    assert default.metrics["controller"]["horizon"] == 13
