"""softpinch.track against the command: the same rows and summary, and its refusals."""

import csv

import numpy as np
import pytest

import softpinch
from conftest import cli, read_json, without


def test_the_track_equals_the_commands(tmp_path):
    cli("track", "paper", "--set", "c_phi=0", "--t-end", "40", "--envelope", "--no-plot", "--out", tmp_path / "cli")
    t = softpinch.track("paper", set={"c_phi": 0}, t_end=40, envelope=True)
    j = read_json(tmp_path / "cli/track.json")
    assert without(t["summary"], "wall_seconds") == without(j, "wall_seconds")
    with open(tmp_path / "cli/family_track.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(t["rows"]["t"]) == j["rows"] > 5
    for name, values in t["rows"].items():
        np.testing.assert_array_equal(values, [float(r[name]) for r in rows], err_msg=name)
    assert (t["rows"]["member_found"] == 1).all()


def test_the_track_refuses_bad_input():
    with pytest.raises(softpinch.InputError, match="window 0: allowed"):
        softpinch.track(window=0)
    with pytest.raises(softpinch.InputError, match="c_phi"):
        softpinch.track(set={"c_phi": -1})
