"""The module's surface: names, docstrings, parameters and the desired compressions, each
against the command's own output."""

import pathlib

import numpy as np
import pytest

import softpinch
from conftest import TEST_SCENARIOS, cli, read_json

API = ["parameters", "parameter_info", "desired_compression", "simulate", "equilibrium", "stability",
       "continuation", "study", "view", "Run", "Equilibrium", "Stability", "Branch", "Study", "InputError"]


def test_every_name_has_a_docstring():
    assert softpinch.__version__.count(".") == 2
    for name in API:
        obj = getattr(softpinch, name)
        assert obj.__doc__ and len(obj.__doc__) > 40, name
    for cls in (softpinch.Run, softpinch.Equilibrium, softpinch.Stability, softpinch.Branch, softpinch.Study):
        for attr, value in vars(cls).items():
            if not attr.startswith("_"):
                assert value.__doc__, f"{cls.__name__}.{attr} has no docstring"
    text = __import__("pydoc").render_doc(softpinch)
    for name in API:
        assert name in text


def test_parameters_equal_the_commands(tmp_path):
    cli("simulate", "centred", "--set", "k1=3e5", "--t-end", "0.01", "--no-plot", "--out", tmp_path)
    expected = read_json(tmp_path / "summary.json")["parameters"]
    got = softpinch.parameters("centred", set={"k1": 3e5, "t_end": 0.01})
    assert got == expected
    assert softpinch.parameters("centred", set=["k1=3e5", "t_end=0.01"]) == expected
    assert softpinch.parameters("centred", set={"k1": 2.5e5})["k1"] == 2.5e5


def test_parameter_info_covers_every_parameter():
    info = softpinch.parameter_info()
    assert set(softpinch.parameters()) <= set(info)
    assert info["k1"]["table"] and info["k1"]["unit"] and info["k1"]["allowed"]
    assert info["method"]["allowed"] == ["dopri5", "dop853", "rk4", "rodas4", "ros34pw2", "auto"]


def test_desired_compression_equals_the_commands(tmp_path):
    cli("simulate", "paper", "--set", "f_d=1.5", "--t-end", "0.01", "--no-plot", "--out", tmp_path)
    s = read_json(tmp_path / "summary.json")
    d = softpinch.desired_compression("paper", set={"f_d": 1.5})
    assert [d["dx_d1"], d["dx_d2"]] == s["desired_compression"]
    assert d["F"] == s["desired_force"]


def test_a_scenario_file_by_path():
    # contact_lost.toml extends paper with f_d = 0.02: the file is read, not the default; the
    # initial compressions start at the desired ones, which f_d sets.
    p = softpinch.parameters(f"{TEST_SCENARIOS}/contact_lost.toml")
    paper = softpinch.parameters("paper")
    assert p["f_d"] == 0.02 and paper["f_d"] != 0.02
    assert p["dx1_0"] < paper["dx1_0"]
    same = {k for k in paper if k not in ("f_d", "dx1_0", "dx2_0")}
    assert {k: p[k] for k in same} == {k: paper[k] for k in same}


def test_bad_input_raises_input_error_with_the_commands_line():
    r = cli("parameters", "papr", check=False)
    assert r.returncode == 2
    line = r.stderr.strip().removeprefix("softpinch: error: ")
    with pytest.raises(softpinch.InputError) as e:
        softpinch.parameters("papr")
    assert str(e.value) == line
    assert isinstance(e.value, ValueError)
    for bad in ({"k1": -1.0}, {"no_such_setting": 1.0}, {"k1": [1, 2]}, "k1=1"):
        with pytest.raises(softpinch.InputError):
            softpinch.parameters("paper", set=bad)
    with pytest.raises(softpinch.InputError, match="k1"):
        softpinch.simulate(set={"k1": -1.0})


def test_numpy_scalars_in_set_are_numbers_and_bools():
    plain = softpinch.parameters("paper", set={"k1": 200000, "c_phi": 0.25})
    numpy = softpinch.parameters("paper", set={"k1": np.int64(200000), "c_phi": np.float64(0.25)})
    assert numpy == plain
    p32 = softpinch.parameters("paper", set={"c_phi": np.float32(0.25)})
    assert p32["c_phi"] == 0.25  # exact in float32
    assert softpinch.parameters("paper", set={"gravity_compensation": np.bool_(True)})["gravity_compensation"] is True
    with pytest.raises(softpinch.InputError, match=r"set = 3: allowed is a dict"):
        softpinch.parameters("paper", set=3)
    with pytest.raises(softpinch.InputError, match="allowed is a number, a bool or a str"):
        softpinch.parameters("paper", set={"k1": [1, 2]})


def test_paths_are_accepted_wherever_a_scenario_or_study_is(tmp_path, small_study):
    path = pathlib.Path(TEST_SCENARIOS) / "contact_lost.toml"
    assert softpinch.parameters(path) == softpinch.parameters(str(path))
    assert softpinch.desired_compression(path) == softpinch.desired_compression(str(path))
    assert softpinch.simulate(path).status == "contact_lost"
    st = softpinch.study(small_study, out=tmp_path / "s", plot=False)  # small_study is a Path
    assert st.samples["sample"].size == 4  # 2 c_phi x 2 k
    with pytest.raises(softpinch.InputError, match=r"scenario = 3: allowed is a name or a path"):
        softpinch.parameters(3)


def test_every_class_says_what_it_holds(tmp_path, small_study):
    assert repr(softpinch.simulate(t_end=0.1)).startswith("<softpinch.Run paper: held at t = 0.1")
    st = softpinch.stability("paper")
    assert repr(st).startswith(f"<softpinch.Stability paper: {st.verdict}, spectral abscissa ")
    b = softpinch.continuation(param="k", start=3e5, stop=2.9e5)
    assert repr(b) == f"<softpinch.Branch k: done, {len(b.points['index'])} points, 0 special, ended {b.end}>"
    s = softpinch.study(small_study, out=tmp_path / "s", plot=False)
    assert repr(s) == f"<softpinch.Study {s.name}: 4 samples in {tmp_path / 's'}>"


def has_content(value):
    """Whether VALUE says something: a non-empty array, text or container, a finite number."""
    if isinstance(value, np.ndarray):
        return value.size > 0
    if isinstance(value, (str, list, dict, tuple)):
        return len(value) > 0
    if isinstance(value, bool):
        return True
    if isinstance(value, (int, float)):
        return np.isfinite(value)
    return value is not None


def test_every_property_of_every_class_has_content(tmp_path, small_study):
    # Cases where each holds something: a run, X_d and its linearisation, a branch through a
    # Hopf point that stopped at its step limit (its message says so), a study with its maps.
    eq = softpinch.equilibrium("paper")
    branch = softpinch.continuation("paper", param="k", start=1e5, stop=1e4, set={"c_phi": 0}, ds_max=0.05,
                                    max_steps=30)
    cases = {
        softpinch.Run: softpinch.simulate("paper", t_end=0.2),
        softpinch.Equilibrium: eq,
        softpinch.Stability: softpinch.stability(eq),
        softpinch.Branch: branch,
        softpinch.Study: softpinch.study(small_study, out=tmp_path / "s"),
    }
    for cls, obj in cases.items():
        names = [name for name, v in vars(cls).items() if isinstance(v, property)]
        assert names, cls
        for name in names:
            assert has_content(getattr(obj, name)), f"{cls.__name__}.{name} = {getattr(obj, name)!r:.200}"
    assert branch.special_points[0]["type"] == "hopf" and branch.end == "max_steps"
    assert branch.message == "max_steps: 30 steps"
