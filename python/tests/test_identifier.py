"""An identifier trained from numpy arrays equals the one anpc.track (and `anpc track`) trains on
the same data; its predictions fit them."""

import numpy as np
import pytest
from conftest import read_json

import anpc


def without_seconds(j):
    """A model file without the wall time its training took."""
    if isinstance(j, dict):
        return {k: without_seconds(v) for k, v in j.items() if not k.endswith("seconds")}
    return j


@pytest.fixture(scope="module")
def data():
    return anpc.identification_data("lemniscate")


def test_training_from_arrays_gives_tracks_identifier(data, tmp_path):
    train, valid = data["training"], data["validation"]
    assert train["torques"].shape[1] == 2
    assert train["poses"].shape == (train["torques"].shape[0] + 1, 3)
    result = anpc.IdentifierModel.train(train["torques"], train["poses"], train["sample_time_s"],
                                        valid["torques"], valid["poses"], seed=1)
    model = result.identifier
    tracked = anpc.track("lemniscate", horizon=1).identifier
    model.save(str(tmp_path / "arrays.json"))
    tracked.save(str(tmp_path / "track.json"))
    assert without_seconds(read_json(tmp_path / "arrays.json")) == without_seconds(
        read_json(tmp_path / "track.json"))
    loaded = anpc.IdentifierModel.load(str(tmp_path / "arrays.json"))

    series, parallel = loaded.predict(valid["torques"], valid["poses"], valid["sample_time_s"])
    n = valid["torques"].shape[0]
    assert series.shape == (n, 3) and parallel.shape == (n, 3)
    # One sample ahead from each measured pose, the position is within a millimetre.
    assert np.sqrt(np.mean((series[:, :2] - valid["poses"][1:, :2]) ** 2)) < 1e-3


def test_bad_arrays_raise(data):
    train = data["training"]
    with pytest.raises(ValueError, match=r"training data: expected torques of shape \(n, 2\)"):
        anpc.IdentifierModel.train(train["torques"], train["poses"][:-1], 0.5, train["torques"],
                                   train["poses"])
    with pytest.raises(ValueError, match="expected a sample time > 0"):
        anpc.IdentifierModel.train(train["torques"], train["poses"], 0.0, train["torques"],
                                   train["poses"])
