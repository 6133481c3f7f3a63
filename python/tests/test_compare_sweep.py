"""anpc.compare and anpc.sweep give the files of `anpc compare` and `anpc sweep` (compare.csv,
compare.md, compare.json's runs; sweep.csv) to the last digit, except the steps' wall times."""

import math

import numpy as np
import pytest
from conftest import WALL_CLOCK, cell, read_csv, read_json, same_number, short_scenario

import anpc

TIMINGS = WALL_CLOCK


def assert_table_equals_file(result, path):
    """result.rows and .columns hold the file's cells, bar the wall times."""
    header, rows = read_csv(path)
    assert list(result.columns) == header
    assert [list(r) for r in result.rows] == [header] * len(rows)
    for i, column in enumerate(header):
        values = result.columns[column]
        if isinstance(values, np.ndarray):
            assert values.dtype == np.float64 and values.shape == (len(rows),)
        if column in TIMINGS:
            continue
        expected = [cell(r[i]) for r in rows]
        assert all(same_number(a, b) for a, b in zip(list(values), expected)), column
        assert all(same_number(row[column], b) for row, b in zip(result.rows, expected)), column


def without_timing_column(text):
    header, *rows = [line.split(",") for line in text.splitlines()]
    keep = [i for i, h in enumerate(header) if h not in TIMINGS]
    return [[r[i] for i in keep] for r in [header, *rows]]


@pytest.fixture(scope="module")
def short_cases(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("scenarios")
    return [short_scenario(tmp, "lemniscate", 12.0), short_scenario(tmp, "square", 10.0)]


def test_compare_equals_the_tool(short_cases, cli_run):
    files = [str(p) for p in short_cases]
    out = cli_run("compare", "--scenario", *files, "--seed", "4", "--no-plots")
    result = anpc.compare(files, seed=4)

    assert_table_equals_file(result, out / "compare.csv")
    assert without_timing_column(result.csv) == \
        without_timing_column((out / "compare.csv").read_text())
    assert len(result.rows) == 8
    assert [r["controller"] for r in result.rows[:4]] == [
        "anpc (neural)", "anpc (nominal model)", "kanayama", "linear-mpc"]
    runs = read_json(out / "compare.json")["runs"]
    strip = lambda r: {k: v for k, v in r.items() if k != "compute_time_us"}  # noqa: E731
    assert [strip(r) for r in result.runs] == [strip(r) for r in runs]
    # compare.md rounds to a few digits, which the wall times do not reach.
    assert result.markdown == (out / "compare.md").read_text()


def test_compare_rejects_no_scenario_and_a_bad_name():
    with pytest.raises(ValueError, match="at least one scenario"):
        anpc.compare([])
    with pytest.raises(ValueError, match="nosuch"):
        anpc.compare(["nosuch"])


def test_sweep_equals_the_tool(short_cases, cli_run):
    scenario = str(short_cases[0])
    out = cli_run("sweep", "--scenario", scenario, "--q", "1,100", "--r", "0.1,10",
                  "--seeds", "3,4", "--horizon", "2", "--no-plots")
    result = anpc.sweep(scenario, q=[1, 100], r=[0.1, 10], seeds=[3, 4], horizon=2)

    assert_table_equals_file(result, out / "sweep.csv")
    assert without_timing_column(result.csv) == \
        without_timing_column((out / "sweep.csv").read_text())
    assert len(result.rows) == 8
    assert [(r["seed"], r["q"], r["r"]) for r in result.rows[:3]] == [
        (3, 1, 0.1), (3, 1, 10), (3, 100, 0.1)]


def test_sweep_takes_controller_options(short_cases, cli_run):
    scenario = str(short_cases[1])
    out = cli_run("sweep", "--scenario", scenario, "--q", "10", "--r", "0.1",
                  "--predictor", "nominal", "--feedforward", "model-inverse", "--no-plots")
    result = anpc.sweep(scenario, q=10, r=0.1, predictor="nominal", feedforward="model-inverse")
    assert_table_equals_file(result, out / "sweep.csv")
    # The scenario's horizon, in time (horizon 0): horizon_s over the sample time.
    d = anpc.Scenario.from_yaml(scenario).to_dict()
    assert d["controller"]["horizon"] == 0
    assert result.rows[0]["N"] == round(d["controller"]["horizon_s"] / d["sample_time_s"])
    assert not math.isnan(result.rows[0]["mse_x"])
    with pytest.raises(ValueError, match="predictor"):
        anpc.sweep(scenario, q=10, r=0.1, predictor="oracle")
    with pytest.raises(ValueError, match="--q and --r"):
        anpc.sweep(scenario, q=[], r=0.1)
