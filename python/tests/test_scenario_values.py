"""A scenario's values as attributes: to_dict()'s keys, nested sections as views, read-only."""

import pytest

import anpc


def test_values_read_as_attributes():
    s = anpc.Scenario.from_yaml("square")
    d = s.to_dict()
    assert s.duration_s == d["duration_s"]
    assert s.plant.mass_kg == d["plant"]["mass_kg"]
    assert s.trajectory.kind == "square"
    assert s.controller.q == d["controller"]["q"]
    assert s.plant.to_dict() == d["plant"]


def test_an_unknown_value_names_the_ones_there_are():
    s = anpc.Scenario.from_yaml("lemniscate")
    with pytest.raises(AttributeError, match="scenario.plant has no value 'masss'; it has: .*mass_kg"):
        s.plant.masss


def test_values_are_read_only():
    with pytest.raises(AttributeError, match="read-only"):
        anpc.Scenario.from_yaml("lemniscate").plant.mass_kg = 2.0
