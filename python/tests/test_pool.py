"""Runs in a process pool equal the serial ones: scenarios and trained models pickle as their
files do, and a run depends only on them."""

import concurrent.futures
import pickle

from conftest import without_timings

import anpc


def metrics(scenario, q, model, feedforward_model):
    r = anpc.track(scenario, horizon=5, q=q, model=model, feedforward_model=feedforward_model)
    return without_timings(r.metrics)


def test_a_process_pool_gives_the_serial_runs():
    scenario = anpc.Scenario.from_yaml("lemniscate")
    trained = anpc.track(scenario, horizon=5)
    args = [(scenario, q, trained.identifier, trained.feedforward) for q in (10.0, 1000.0)]
    serial = [metrics(*a) for a in args]
    with concurrent.futures.ProcessPoolExecutor(max_workers=2) as pool:
        pooled = list(pool.map(metrics, *zip(*args)))
    assert pooled == serial
    assert serial[0]["mse"] != serial[1]["mse"]


def test_pickles_read_back_as_the_same_objects(tmp_path):
    scenario = anpc.Scenario.from_yaml("square")
    assert pickle.loads(pickle.dumps(scenario)).to_dict() == scenario.to_dict()
    trained = anpc.track(scenario, horizon=1)
    for model, name in ((trained.identifier, "identifier"), (trained.feedforward, "feedforward")):
        again = pickle.loads(pickle.dumps(model))
        model.save(str(tmp_path / f"{name}-a.json"))
        again.save(str(tmp_path / f"{name}-b.json"))
        assert (tmp_path / f"{name}-a.json").read_text() == (tmp_path / f"{name}-b.json").read_text()
