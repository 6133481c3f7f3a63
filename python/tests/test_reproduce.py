"""anpc.reproduce gives the numbers `anpc reproduce` writes: each paper case's metrics.json and
trajectory.csv, the sweep's sweep.csv and results.json's identification, bar the wall times."""

import csv

import pytest
from conftest import WALL_CLOCK, read_json, same_number, without_timings

import anpc

CASES = ["lemniscate-n1", "lemniscate-n5", "square-n1", "square-n5"]


@pytest.fixture(scope="module")
def both(cli_run):
    out = cli_run("reproduce", "--seed", "2", "--q", "1,100", "--r", "0.1")
    return out, anpc.reproduce(seed=2, q=[1, 100], r=[0.1])


def test_the_cases_equal_the_tool(both):
    out, result = both
    assert len(result.cases) == len(CASES) == len(result.trajectories)
    for case, metrics, trajectory in zip(CASES, result.cases, result.trajectories):
        assert without_timings(metrics) == without_timings(read_json(out / "runs" / case /
                                                                     "metrics.json")), case
        with open(out / "runs" / case / "trajectory.csv") as f:
            rows = list(csv.DictReader(f))
        assert list(trajectory) == list(rows[0])
        for column, values in trajectory.items():
            if column != "compute_us":
                assert values.tolist() == [float(r[column]) for r in rows], (case, column)


def test_the_sweep_and_the_identifier_equal_the_tool(both):
    out, result = both
    with open(out / "sweep" / "sweep.csv") as f:
        rows = list(csv.DictReader(f))
    assert [(r["q"], r["r"], r["N"]) for r in result.sweep] == [(1, 0.1, 5), (100, 0.1, 5)]
    for mine, theirs in zip(result.sweep, rows):
        for column, text in theirs.items():
            if column != "scenario" and column not in WALL_CLOCK:
                assert same_number(mine[column], float(text)), column
    strip = lambda text: [line.rsplit(",", len(WALL_CLOCK))[0]  # noqa: E731
                          for line in text.splitlines()]
    assert strip(result.sweep_csv) == strip((out / "sweep" / "sweep.csv").read_text())
    assert result.identification == read_json(out / "results.json")["identification"]
    again = anpc.track("lemniscate", horizon=5, seed=2, model=result.identifier,
                       feedforward_model=result.feedforward)
    assert without_timings(again.metrics)["mse"] == result.cases[1]["mse"]
