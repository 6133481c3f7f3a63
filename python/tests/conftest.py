"""Shared fixtures: the repository and the command-line tool the tests compare anpc with."""

import csv
import json
import math
import os
import pathlib
import subprocess

import pytest

import anpc

SOURCE_DIR = pathlib.Path(os.environ.get("ANPC_SOURCE_DIR",
                                         pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture(scope="session")
def source_dir():
    return SOURCE_DIR


@pytest.fixture(scope="session")
def cli_track(tmp_path_factory):
    """Runs `anpc track ARGS` once per argument list; returns its output folder."""
    cli = os.environ.get("ANPC_CLI")
    if not cli:
        pytest.skip("ANPC_CLI (the anpc tool) not set; ctest sets it")
    done = {}

    def run(*args):
        if args not in done:
            out = tmp_path_factory.mktemp("track")
            subprocess.run([cli, "track", *args, "--out", str(out), "--no-plots"], check=True,
                           cwd=SOURCE_DIR, stdout=subprocess.DEVNULL)
            done[args] = out
        return done[args]

    return run


@pytest.fixture(scope="session")
def cli_run(tmp_path_factory):
    """Runs `anpc COMMAND ARGS --out DIR`; returns DIR."""
    cli = os.environ.get("ANPC_CLI")
    if not cli:
        pytest.skip("ANPC_CLI (the anpc tool) not set; ctest sets it")

    def run(command, *args):
        out = tmp_path_factory.mktemp(command)
        subprocess.run([cli, command, *args, "--out", str(out)], check=True, cwd=SOURCE_DIR,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        return out

    return run


def read_csv(path):
    """(header, rows): a CSV file of the tool as text cells."""
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def cell(text):
    """A CSV cell as Python reads the number the tool wrote (its shortest exact text)."""
    try:
        return float(text)
    except ValueError:
        return text


def same_number(a, b):
    """Equal to the last digit, NaN equal to NaN."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def short_scenario(tmp_path, base, duration_s):
    """A scenario file: `base` (a built-in name) run for duration_s [s]."""
    d = anpc.Scenario.from_yaml(base).to_dict()
    d["duration_s"] = duration_s
    path = tmp_path / f"{base}-{duration_s:g}s.yaml"
    path.write_text(anpc.Scenario.from_dict(d).to_yaml())
    return path


# The columns of the tables of runs that are wall-clock times (anpc.metric_columns()): the only
# ones that differ between two runs of the same thing.
WALL_CLOCK = tuple(c["name"] for c in anpc.metric_columns() if c["wall_clock"])


def without_timings(metrics):
    """metrics.json without the wall times of the steps, which differ from run to run."""
    return {k: v for k, v in metrics.items() if k != "compute_time_us"}


def read_json(path):
    with open(path) as f:
        return json.load(f)
