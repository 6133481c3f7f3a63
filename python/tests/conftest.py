"""Shared fixtures: the repository and the command-line tool the tests compare anpc with."""

import json
import os
import pathlib
import subprocess

import pytest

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


def without_timings(metrics):
    """metrics.json without the wall times of the steps, which differ from run to run."""
    return {k: v for k, v in metrics.items() if k != "compute_time_us"}


def read_json(path):
    with open(path) as f:
        return json.load(f)
