"""anpc.identify gives the files of `anpc identify`: metrics.json, model.json and
identification.csv, to the last digit (only the training's wall time differs)."""

import json

import numpy as np
import pytest
from conftest import read_csv, read_json

import anpc

CASES = [
    (["--scenario", "lemniscate", "--seed", "3", "--samples", "200",
      "--validation-samples", "200"],
     dict(scenario="lemniscate", seed=3, samples=200, validation_samples=200)),
    (["--scenario", "square", "--form", "paper", "--optimizer", "adam", "--samples", "150",
      "--validation-samples", "100", "--disturbance", "paper"],
     dict(scenario="square", form="paper", optimizer="adam", samples=150,
          validation_samples=100, disturbance="paper")),
    (["--scenario", "lemniscate", "--torque-history", "2", "--samples", "200",
      "--validation-samples", "200"],
     dict(scenario="lemniscate", torque_history=2, samples=200, validation_samples=200)),
]


def without_time(d):
    """A file's dict without the training's wall time."""
    d = {k: v for k, v in d.items() if k != "training_seconds"}
    if isinstance(d.get("training"), dict):
        d["training"] = {k: v for k, v in d["training"].items() if "second" not in k}
    return d


@pytest.mark.parametrize("args,kwargs", CASES)
def test_identify_equals_the_tool(args, kwargs, cli_run, tmp_path):
    out = cli_run("identify", *args)
    result = anpc.identify(**kwargs)

    assert without_time(result.metrics) == without_time(read_json(out / "metrics.json"))
    assert result.metrics["training_seconds"] >= 0.0

    result.identifier.save(str(tmp_path / "model.json"))
    assert without_time(read_json(tmp_path / "model.json")) == \
        without_time(read_json(out / "model.json"))

    header, rows = read_csv(out / "identification.csv")
    for name in ("training", "validation"):
        columns = result.identification[name]
        assert list(columns) == header[1:]
        mine = [r for r in rows if r[0] == name]
        for i, column in enumerate(header[1:], start=1):
            values = columns[column]
            assert isinstance(values, np.ndarray) and values.shape == (len(mine),)
            # The file writes the shortest text that reads back as the double: equal.
            assert values.tolist() == [float(r[i]) for r in mine], (name, column)


def test_the_torque_history_is_chosen_or_given():
    chosen = anpc.identify("lemniscate", samples=200, validation_samples=200)
    assert chosen.identifier.torque_history == 1
    assert chosen.metrics["torque_history"]["chosen_from_data"]
    given = anpc.identify("lemniscate", samples=200, validation_samples=200, torque_history=3)
    assert given.identifier.torque_history == 3
    assert given.metrics["torque_history"] == {"previous_torques": 3, "chosen_from_data": False}


def test_identify_result_runs_in_track():
    result = anpc.identify("square", seed=2, samples=200, validation_samples=200)
    run = anpc.track("square", horizon=1, seed=2, model=result.identifier)
    assert run.metrics["samples"] > 0
    assert result.scenario.seed == 2


@pytest.mark.parametrize("kwargs,message", [
    (dict(form="bad"), "--form"),
    (dict(optimizer="sgd"), "--optimizer"),
    (dict(coordinates="polar"), "--coordinates"),
    (dict(samples=5), "--samples"),
    (dict(validation_samples=2000000), "--validation-samples"),
    (dict(disturbance="wind"), "--disturbance"),
    (dict(torque_history=5), "--torque-history"),
    (dict(seed=-1), "seed"),
])
def test_identify_rejects_bad_settings(kwargs, message):
    with pytest.raises(ValueError, match=message):
        anpc.identify("lemniscate", **kwargs)
