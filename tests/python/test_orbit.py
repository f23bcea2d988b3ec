"""softpinch.orbit against the command: the same summary, period and multipliers, and its refusals."""

import csv

import numpy as np
import pytest

import softpinch
from conftest import cli, read_json, without


def test_the_orbit_equals_the_commands(tmp_path):
    cli("orbit", "paper", "--set", "c_phi=0", "--amplitude", "0.05", "--no-plot", "--out", tmp_path / "cli")
    o = softpinch.orbit("paper", set={"c_phi": 0}, amplitude=0.05)
    j = read_json(tmp_path / "cli/orbit.json")
    assert without(o["summary"], "wall_seconds") == without(j, "wall_seconds")
    assert o["summary"]["verdict"] == "no_orbit"
    with open(tmp_path / "cli/orbit.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(o["period"]["t"]) > 20
    for name, values in o["period"].items():
        np.testing.assert_array_equal(values, [float(r[name]) for r in rows], err_msg=name)
    with open(tmp_path / "cli/orbit_multipliers.csv") as f:
        ms = list(csv.DictReader(f))
    np.testing.assert_array_equal(o["multipliers"].real, [float(m["re"]) for m in ms])
    np.testing.assert_array_equal(o["multipliers"].imag, [float(m["im"]) for m in ms])
    assert o["multiplier_kinds"] == [m["kind"] for m in ms]
    assert o["multiplier_kinds"].count("time") == 1 and o["multiplier_kinds"].count("family") == 4


def test_the_orbit_refuses_bad_input():
    with pytest.raises(softpinch.InputError, match="amplitude 2: allowed"):
        softpinch.orbit(amplitude=2)
    with pytest.raises(softpinch.InputError, match="at eq.json: no such file"):
        softpinch.orbit(at="eq.json")
