"""anpc.study gives the summary `anpc study` writes (summary.csv, summary.md) and its study.csv
bar the steps' wall times, serially and with its runs in a process pool."""

import concurrent.futures
import math

import numpy as np
import pytest
from conftest import WALL_CLOCK, cell, read_csv, same_number

import anpc

# Fast controllers (the nominal predictor with the model-inverse feedforward, Kanayama): no
# network is trained. Two variations and two seeds: four (variation, seed) groups.
SUITE = """name: small
base: square
seeds: 3-4
controllers:
  - kanayama
  - {name: model-inverse, like: anpc-nominal, controller: {feedforward: model-inverse, horizon: 2}}
variations:
  - name: plain
    scenario: {duration_s: 10}
  - name: late
    scenario: {duration_s: 10, sensor: {delay_samples: 1}}
"""


def without_timing(text):
    """study.csv without its last columns, the steps' wall times."""
    return [line.rsplit(",", len(WALL_CLOCK))[0] for line in text.splitlines()]


def comparable(result):
    """What two runs of a study share bit for bit (NaN as None, to compare equal)."""
    def number(v):
        return None if isinstance(v, float) and math.isnan(v) else v
    return (result.summary, result.summary_csv, result.summary_markdown,
            without_timing(result.csv),
            [{k: number(v) for k, v in r.items() if k not in WALL_CLOCK} for r in result.rows])


@pytest.fixture(scope="module")
def suite(tmp_path_factory):
    path = tmp_path_factory.mktemp("suite") / "small.yaml"
    path.write_text(SUITE)
    return path


@pytest.fixture(scope="module")
def serial(suite):
    return anpc.study(suite)


def test_study_equals_the_tool(suite, serial, cli_run):
    out = cli_run("study", "--suite", str(suite), "--no-plots", "--no-report")
    assert serial.summary_csv == (out / "summary.csv").read_text()
    assert serial.summary_markdown == (out / "summary.md").read_text()
    assert without_timing(serial.csv) == without_timing((out / "study.csv").read_text())

    header, rows = read_csv(out / "summary.csv")
    assert [list(r) for r in serial.summary] == [header] * len(rows)
    for row, expected in zip(serial.summary, rows):
        assert all(same_number(row[c], cell(t)) for c, t in zip(header, expected))
    assert sum(r["winner"] for r in serial.summary) == 2

    header, rows = read_csv(out / "study.csv")
    assert list(serial.columns) == header
    assert serial.columns["seed"] == [3, 4, 3, 4, 3, 4, 3, 4]
    for i, column in enumerate(header[4:-len(WALL_CLOCK)], start=4):  # the wall times apart
        values = serial.columns[column]
        assert isinstance(values, np.ndarray) and values.shape == (len(rows),)
        assert all(same_number(a, float(r[i])) for a, r in zip(values.tolist(), rows)), column


def test_a_process_pool_gives_the_serial_study(suite, serial):
    with concurrent.futures.ProcessPoolExecutor(max_workers=2) as pool:
        pooled = anpc.study(suite, executor=pool)
    assert comparable(pooled) == comparable(serial)


def test_a_thread_pool_and_other_seeds(suite, cli_run):
    out = cli_run("study", "--suite", str(suite), "--seeds", "5", "--no-plots", "--no-report")
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        result = anpc.study(str(suite), seeds=[5], executor=pool)
    assert result.summary_csv == (out / "summary.csv").read_text()
    assert {r["seed"] for r in result.rows} == {5}
    assert anpc.study(suite, seeds="5").summary_csv == result.summary_csv
    assert all(math.isfinite(r["median_position_rms_after_m"]) for r in result.summary)


def test_a_bad_suite_names_the_key(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(SUITE.replace("seeds: 3-4", "seeds: 3-4\ncolour: red"))
    with pytest.raises(ValueError, match="colour"):
        anpc.study(bad)
    good = tmp_path / "good.yaml"
    good.write_text(SUITE)
    with pytest.raises(ValueError, match="seeds: expected seeds such as"):
        anpc.study(good, seeds="z")
