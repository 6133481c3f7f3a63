"""anpc.identify(log=...) learns from a robot's log as `anpc identify --log` does: the same
metrics to the last digit, and a bad log is one InputError."""

import math

import pytest
from conftest import read_json

import anpc


def test_a_log_gives_the_numbers_of_the_tool(cli_run, tmp_path):
    run = cli_run("track", "--controller", "kanayama", "--duration", "300", "--no-plots")
    log = run / "trajectory.csv"
    out = cli_run("identify", "--log", str(log))
    result = anpc.identify(log=log)
    tool = read_json(out / "metrics.json")
    for key in ("validation_mse_parallel", "validation_mse_5_steps_ahead", "check"):
        assert result.metrics[key] == tool[key], key
    # No plant to differentiate: NaN (null in the tool's metrics.json).
    assert math.isnan(result.metrics["jacobian_error"]["x"])
    assert tool["jacobian_error"]["x"] is None


def test_a_bad_log_is_one_input_error(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,tau_r,x,y,theta\n0,0,0,0,0\n")
    with pytest.raises(anpc.InputError, match="missing column 'tau_l'"):
        anpc.identify(log=bad)
