"""Every public function against arguments of every wrong kind: numpy scalars, paths, None,
huge, negative, NaN, empty and multi-line strings, containers, plain objects. Nothing crashes
or hangs (the sweep runs in a child process with a time limit); each refusal is one line, and
a type refused names the argument and what it allows. inspect.signature works on each."""

import inspect
import pathlib
import subprocess
import sys
import textwrap

import softpinch

SWEEP = textwrap.dedent(
    """\
    import pathlib, sys, tempfile
    import numpy as np
    import softpinch
    tmp = pathlib.Path(tempfile.mkdtemp())
    bad = [None, -1, -1e300, 1e300, float("nan"), np.int64(-5), np.float32(1e30), np.bool_(True),
           pathlib.Path("/nonexistent"), "", "x\\ny", [1, 2], {"a": 1}, object()]
    calls = {
        "parameters": dict(scenario="paper", set=None),
        "desired_compression": dict(scenario="paper", set=None),
        "simulate": dict(scenario="paper", set=None, t_end=0.01, dt_out=None, method=None, max_steps=None,
                         max_rows=None),
        "equilibrium": dict(scenario="paper", set=None, solver="nlopt"),
        "stability": dict(at="paper", set=None),
        "continuation": dict(scenario="paper", param="k", start=3e5, stop=2.99e5, set=None, phase="rolling",
                             ds=None, ds_max=None, max_steps=None, path_tol=None),
        "track": dict(scenario="paper", set=None, t_end=1.0, window=None, dt_out=None, envelope=False,
                      tolerance=None, out=None, plot=False),
        "orbit": dict(scenario="paper", set={"c_phi": 0}, from_simulation=None, at=None, amplitude=0.05,
                      tolerance=None, out=None, plot=False),
        "study": dict(study="nonexistent_study", set=None, threads=None, out=tmp / "s", fresh=False, plot=False,
                      progress=False, max_samples=None, max_steps=None),
        "view": dict(run_dir=str(tmp), out=None),
    }
    bad_lines = 0
    for name, kw in calls.items():
        f = getattr(softpinch, name)
        for key in kw:
            for b in bad:
                args = dict(kw)
                args[key] = b
                try:
                    f(**args)
                    continue
                except (softpinch.InputError, TypeError, ValueError, OSError, RuntimeError) as e:
                    msg = str(e)
                    refused_type = isinstance(e, TypeError) and not isinstance(e, softpinch.InputError)
                    fine = "\\n" not in msg.strip() and "incompatible function arguments" not in msg
                    if refused_type:
                        fine = fine and msg.startswith(f"softpinch.{name}: {key} = ")
                except Exception as e:  # anything else is a fault of the module
                    msg, fine = f"{type(e).__name__}: {e}", False
                if not fine:
                    bad_lines += 1
                    print(f"{name}({key}={b!r:.30}): {msg[:200]!r}")
    print("bad", bad_lines)
    """
)


def test_no_argument_crashes_hangs_or_gives_a_message_of_several_lines(tmp_path):
    r = subprocess.run([sys.executable, "-c", SWEEP], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.strip().endswith("bad 0"), r.stdout[-3000:]


def test_every_function_has_its_signature():
    for name in softpinch.__all__:
        obj = getattr(softpinch, name)
        if inspect.isclass(obj):
            continue
        sig = inspect.signature(obj)
        assert name == "parameter_info" or name == "stop" or sig.parameters, name
    assert list(inspect.signature(softpinch.simulate).parameters)[:3] == ["scenario", "set", "t_end"]
    assert inspect.signature(softpinch.continuation).parameters["start"].default is inspect.Parameter.empty


def test_a_wrong_type_names_the_argument_and_what_it_allows():
    import pytest
    with pytest.raises(TypeError, match=r"^softpinch.simulate: t_end = '10': allowed is a number or None$"):
        softpinch.simulate(t_end="10")
    with pytest.raises(TypeError, match=r"^softpinch.track: envelope = 'yes': allowed is True or False$"):
        softpinch.track(envelope="yes")
    with pytest.raises(TypeError, match=r"^softpinch.continuation: start is required$"):
        softpinch.continuation(stop=2e5)
    with pytest.raises(TypeError, match=r"no argument 'tend'; allowed are scenario, set, t_end"):
        softpinch.simulate(tend=3)
    with pytest.raises(TypeError, match=r"^softpinch.study: threads = 2.5: allowed is a whole number or None$"):
        softpinch.study("x", threads=2.5, out=pathlib.Path("/nonexistent/x"))
