"""Ctrl-C: SIGINT sent to a Python process in the middle of each stage raises
KeyboardInterrupt within a second; an interrupted study resumes to the uninterrupted result."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

import softpinch
from conftest import cli

CHILD = textwrap.dedent(
    """\
    import sys, time
    import softpinch
    stage, arg = sys.argv[1], sys.argv[2]
    print("started", flush=True)
    try:
        if stage == "simulate":
            softpinch.simulate("paper", t_end=1e5, dt_out=1.0)
        elif stage == "study":
            softpinch.study(arg, out=sys.argv[3], threads=2, plot=False)
        elif stage == "equilibrium":
            while True:
                softpinch.equilibrium("paper", solver="nlopt")
        elif stage == "continuation":
            softpinch.continuation("paper", param="k", start=3e5, stop=1e4, ds=1e-4, ds_max=1e-4, max_steps=10**6)
    except KeyboardInterrupt:
        print("interrupted", flush=True)
        sys.exit(42)
    print("finished", flush=True)
    """
)

LONG_STUDY = textwrap.dedent(
    """\
    scenario = "paper"
    [set]
    t_end = 20.0
    c_phi = 0.0
    [random]
    method = "sobol"
    samples = 160
    seed = 3
    [[random.input]]
    name = "spin_rate0"
    low = 0.0
    high = 10.0
    """
)


def interrupt_child(*args, after=1.5):
    """Starts the child at stage ARGS, sends SIGINT AFTER seconds into it; returns (exit code,
    seconds from the signal to the child's "interrupted" line)."""
    p = subprocess.Popen([sys.executable, "-c", CHILD, *map(str, args)], stdout=subprocess.PIPE, text=True,
                         env=os.environ)
    assert p.stdout.readline().strip() == "started"
    time.sleep(after)
    assert p.poll() is None, "the stage ended before the signal"
    t0 = time.monotonic()
    p.send_signal(signal.SIGINT)
    line = p.stdout.readline().strip()
    seconds = time.monotonic() - t0
    code = p.wait(timeout=30)
    assert line == "interrupted", line
    return code, seconds


@pytest.mark.parametrize("stage", ["simulate", "equilibrium", "continuation"])
def test_each_stage_stops_within_a_second(stage):
    code, seconds = interrupt_child(stage, "-")
    assert code == 42
    assert seconds < 1.0, f"{stage}: {seconds:.2f} s from SIGINT to KeyboardInterrupt"


def test_an_interrupted_study_resumes_to_the_uninterrupted_result(tmp_path):
    study = tmp_path / "long.toml"
    study.write_text(LONG_STUDY)
    code, seconds = interrupt_child("study", study, tmp_path / "py", after=1.0)
    assert code == 42 and seconds < 1.0, seconds
    with open(tmp_path / "py/samples.csv") as f:
        kept = sum(1 for _ in f) - 1
    assert 0 < kept < 160, kept
    resumed = softpinch.study(str(study), out=tmp_path / "py", threads=2, plot=False)
    cli("study", study, "--no-plot", "--quiet", "--out", tmp_path / "cli")
    assert (tmp_path / "py/samples.csv").read_bytes() == (tmp_path / "cli/samples.csv").read_bytes()
    assert len(resumed.samples["sample"]) == 160


def test_stop_ends_a_call_in_another_thread_within_a_second():
    import threading
    assert softpinch.stop() is False  # nothing runs: nothing is asked
    outcome = {}

    def long_run():
        try:
            softpinch.simulate("paper", t_end=1e5, dt_out=1.0)
            outcome["how"] = "finished"
        except KeyboardInterrupt:
            outcome["how"] = "interrupted"
            outcome["at"] = time.monotonic()

    worker = threading.Thread(target=long_run)
    worker.start()
    time.sleep(0.5)
    assert worker.is_alive()
    t0 = time.monotonic()
    assert softpinch.stop() is True
    worker.join(timeout=10)
    assert outcome.get("how") == "interrupted", outcome
    assert outcome["at"] - t0 < 1.0
    assert softpinch.simulate("paper", t_end=0.1).status == "held"  # the request was cleared
