"""equilibrium, stability and continuation against the commands: the same numbers."""

import csv
import os

import numpy as np
import pytest

import softpinch
from conftest import TEST_SCENARIOS, cli, read_json, without

WALL = ("wall_seconds",)


def test_the_equilibrium_equals_the_commands(tmp_path):
    cli("equilibrium", "paper", "--out", tmp_path / "cli")
    eq = softpinch.equilibrium("paper")
    assert eq.converged and eq.status == "converged" and eq.failure == "none"
    j = read_json(tmp_path / "cli/equilibrium.json")
    assert without(eq.as_dict(), *WALL) == without(j, *WALL)
    np.testing.assert_array_equal(eq.q, j["q"])
    np.testing.assert_array_equal(eq.x, j["x"])
    np.testing.assert_array_equal(eq.quaternion, j["quaternion"])
    assert eq.balance_residual == j["balance_residual"] < 1e-9
    assert eq.claims == j["paper_claims"]
    eq.save(tmp_path / "py")
    assert without(read_json(tmp_path / "py/equilibrium.json"), *WALL) == without(j, *WALL)
    nl = softpinch.equilibrium("paper", solver="nlopt")
    assert nl.converged and abs(nl.q - eq.q).max() < 1e-8
    with pytest.raises(softpinch.InputError, match="solver"):
        softpinch.equilibrium(solver="newton")


def test_the_stability_and_the_hopf_point_equal_the_commands(tmp_path):
    cli("stability", "paper", "--hopf", "c_phi", "--sweep", "c_phi=1e-3:2e-3:3", "--no-plot", "--out", tmp_path)
    j = read_json(tmp_path / "stability.json")
    st = softpinch.stability("paper")
    d = st.as_dict()
    assert d == {k: v for k, v in j.items() if k != "hopf"}
    assert st.verdict == j["verdict"] and st.spectral_abscissa == j["spectral_abscissa"]
    assert st.spin_mode == j["spin_mode"]
    ev = st.eigenvalues
    assert ev.dtype == np.complex128 and ev.shape == (14,)
    assert np.all(np.diff(ev.real) <= 0)
    V, J = st.eigenvectors, st.jacobian
    assert V.shape == (14, 14) and J.shape == (14, 14)
    np.testing.assert_allclose(J @ V, V @ np.diag(ev), atol=1e-8 * abs(ev).max())
    hopf = st.hopf("c_phi")
    assert hopf == j["hopf"]  # the criticality block included
    assert hopf["criticality"]["computed"] and hopf["criticality"]["family_case"] in ("elliptic", "hyperbolic")
    # The sweep: stability_sweep.csv's numbers.
    with open(tmp_path / "stability_sweep.csv") as f:
        rows = list(csv.DictReader(f))
    values = [float(r["c_phi"]) for r in rows]
    sw = st.sweep("c_phi", values)
    assert list(sw["verdict"]) == [r["verdict"] for r in rows]
    for col in ("spectral_abscissa", "spin_re", "spin_im", "spin_damping_ratio"):  # the file's 12 digits
        np.testing.assert_array_equal([float(f"{v:.12g}") for v in sw[col]], [float(r[col]) for r in rows], err_msg=col)
    with pytest.raises(softpinch.InputError, match="cannot be swept"):
        st.sweep("k1", [1e5])
    with pytest.raises(softpinch.InputError):
        st.hopf("k")


def test_stability_at_a_given_equilibrium(tmp_path):
    eq = softpinch.equilibrium("paper")
    st = softpinch.stability(eq)
    assert st.equilibrium["balance_residual"] < 1e-9
    assert st.verdict in ("stable_on_family", "marginal", "unstable")
    eq.save(tmp_path)
    cli("stability", "paper", "--at", tmp_path / "equilibrium.json", "--no-plot", "--out", tmp_path / "cli")
    from_file = softpinch.stability(str(tmp_path / "equilibrium.json"))
    assert from_file.as_dict() == read_json(tmp_path / "cli/stability.json")


def test_the_branch_equals_the_commands(tmp_path):
    cli("continuation", "paper", "--param", "k=3e5:2.6e5", "--no-plot", "--out", tmp_path / "cli")
    b = softpinch.continuation("paper", param="k", start=3e5, stop=2.6e5)
    assert b.status == "done" and b.end == "reached_end"
    pts = b.points
    assert pts["k"][0] == 3e5 and pts["k"][-1] == 2.6e5
    assert pts["index"].dtype == np.int64 and pts["verdict"].dtype == object
    b.save(tmp_path / "py", plot=False)
    for name in ("branch.csv", "special_points.csv", "branch_eigenvalues.csv"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    assert b.special_points == []  # no fold or Hopf point on this stretch
    df = b.to_pandas()
    assert list(df.columns) == list(pts) and (df["k"].to_numpy() == pts["k"]).all()
    assert df["index"].dtype == np.int64
    with pytest.raises(softpinch.InputError, match="param"):
        softpinch.continuation(param="no_such", start=1.0, stop=2.0)


def test_special_points_of_a_branch_with_a_hopf_point(tmp_path):
    # README's undamped branch: the spin mode crosses the imaginary axis near k = 3.5e4.
    args = dict(param="k", start=3e5, stop=1.5e4, set={"c_phi": 0}, ds_max=0.02)
    b = softpinch.continuation("paper", **args)
    cli("continuation", "paper", "--set", "c_phi=0", "--param", "k=3e5:1.5e4", "--ds-max", "0.02", "--no-plot",
        "--out", tmp_path)
    with open(tmp_path / "special_points.csv") as f:
        rows = list(csv.DictReader(f))
    sp = b.special_points
    assert len(sp) == len(rows) >= 1
    assert sp[0]["type"] == "hopf" and isinstance(sp[0]["type"], str)
    assert isinstance(sp[0]["k"], float) and isinstance(sp[0]["iterations"], int)
    for got, want in zip(sp, rows):
        assert set(got) == set(want)
        for key, text in want.items():
            value = got[key]
            assert (str(value) == text) if isinstance(value, str) else value == float(text), key
    # Each special point carries its error in k, and the branch the tolerance it kept.
    assert sp[0]["k_error"] > 0 and sp[0]["refined"] == 1 and sp[0]["located"] == 1


def test_path_tolerance_reaches_the_branch_as_the_flag_does(tmp_path):
    args = dict(param="k", start=3e5, stop=2.6e5, path_tol=1e-5)
    b = softpinch.continuation("paper", **args)
    cli("continuation", "paper", "--param", "k=3e5:2.6e5", "--path-tol", "1e-5", "--no-plot", "--out", tmp_path / "cli")
    b.save(tmp_path / "py", plot=False)
    j = read_json(tmp_path / "py" / "branch.json")
    assert j["options"]["path_tolerance"] == 1e-5 and j["path_error"]["tolerance"] == 1e-5
    assert j["path_error"]["kept"] and j["path_error"]["max_estimate"] <= 1e-5
    assert (tmp_path / "py" / "branch.csv").read_bytes() == (tmp_path / "cli" / "branch.csv").read_bytes()
    assert np.all(b.points["path_error"] <= 1e-5)
    with pytest.raises(softpinch.InputError, match="path-tol"):
        softpinch.continuation("paper", param="k", start=3e5, stop=2.6e5, path_tol=0.0)


def test_continuation_refuses_as_the_command_refuses():
    # c_phi does not enter the balance: the command exits 2, Python raises InputError.
    with pytest.raises(softpinch.InputError, match="^param c_phi: "):
        softpinch.continuation(param="c_phi", start=1e-3, stop=1e-2)
    r = cli("continuation", "paper", "--param", "c_phi=1e-3:1e-2", check=False)
    assert r.returncode == 2


def test_a_stored_point_is_checked_and_a_branch_bounded_before_any_work(tmp_path):
    # The polish would move it to another point: refused, as continuation refuses it.
    at = os.path.join(TEST_SCENARIOS, "paper_equilibrium.json")
    with pytest.raises(softpinch.InputError, match="its point is not an equilibrium of the scenario"):
        softpinch.stability(at, set={"f_d": 1.5})
    assert softpinch.stability(at).verdict in ("stable_on_family", "marginal", "unstable")
    # A range that --max-steps steps of ds_max cannot cover, refused up front.
    with pytest.raises(softpinch.InputError, match="at least 3333334 steps"):
        softpinch.continuation("paper", param="k", start=3e5, stop=2e5, ds_max=1e-7, max_steps=10**6)
