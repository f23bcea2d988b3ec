"""Shared fixtures of the Python module's tests: the softpinch command (to compare with) and
small study files."""

import json
import os
import subprocess
import textwrap

import pytest

import softpinch  # noqa: F401  (the module under test, from PYTHONPATH)

EXE = os.environ["SOFTPINCH_EXE"]
TEST_SCENARIOS = os.environ["SOFTPINCH_TEST_SCENARIOS"]


def cli(*args, check=True):
    """Runs `softpinch ARGS`; returns the CompletedProcess (text)."""
    r = subprocess.run([EXE, *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"softpinch {' '.join(map(str, args))} exited {r.returncode}:\n{r.stderr}")
    return r


def read_json(path):
    with open(path) as f:
        return json.load(f)


def without(d, *keys):
    """D without the given keys (at the top level): the wall-clock fields."""
    return {k: v for k, v in d.items() if k not in keys}


SMALL_STUDY = textwrap.dedent(
    """\
    # a small c_phi x k study
    scenario = "paper"
    [set]
    t_end = 1.0
    [[axis]]
    name = "c_phi"
    values = [0.0, 1e-3]
    [[axis]]
    name = "k1"
    tied = ["k2"]
    values = [2e5, 3e5]
    """
)


@pytest.fixture
def small_study(tmp_path):
    path = tmp_path / "small_study.toml"
    path.write_text(SMALL_STUDY)
    return path
