"""Pickle and copy: every result object comes back from pickle, from copy.deepcopy and from
another process with the same data, and does there what the original does."""

import concurrent.futures
import copy
import multiprocessing
import pickle

import numpy as np
import pytest

import softpinch
from conftest import read_json, without


def round_trips(x):
    """X through pickle (the highest protocol) and through copy.deepcopy."""
    return [pickle.loads(pickle.dumps(x, protocol=pickle.HIGHEST_PROTOCOL)), copy.deepcopy(x), copy.copy(x)]


def assert_same_columns(a, b):
    assert list(a) == list(b)
    for name in a:
        assert a[name].dtype == b[name].dtype, name
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)


def assert_same_run(a, b):
    """The same run's data (the summary's wall-clock time aside: B may be another run of it)."""
    assert type(a) is softpinch.Run and repr(a) == repr(b)
    assert (a.scenario, a.status, a.t_stop) == (b.scenario, b.status, b.t_stop)
    assert without(a.summary, "wall_seconds") == without(b.summary, "wall_seconds")
    assert_same_columns(a.trajectory, b.trajectory)


def test_a_run_keeps_its_data_and_saves_the_same_files(tmp_path):
    run = softpinch.simulate("paper", t_end=0.2, set={"k1": 2.5e5, "method": "dop853"})
    run.save(tmp_path / "original", plot=False)
    for k, back in enumerate(round_trips(run)):
        assert_same_run(back, run)
        assert back.summary == run.summary
        assert back.trajectory is not run.trajectory and not back.trajectory["t"].flags.writeable
        back.save(tmp_path / str(k), plot=False)  # the scenario and the run's numbers came back whole
        for name in ("trajectory.csv", "summary.json"):
            got, want = tmp_path / str(k) / name, tmp_path / "original" / name
            if name.endswith(".csv"):
                assert got.read_bytes() == want.read_bytes()
            else:
                assert without(read_json(got), "wall_seconds") == without(read_json(want), "wall_seconds")
    assert read_json(tmp_path / "0/summary.json")["parameters"]["k1"] == 2.5e5


def test_an_equilibrium_and_its_stability_keep_their_data():
    eq = softpinch.equilibrium("paper")
    st = softpinch.stability(eq)
    sweep = st.sweep("c_phi", [1e-3, 3e-3])
    for back in round_trips(eq):
        assert repr(back) == repr(eq) and back.as_dict() == eq.as_dict() and back.claims == eq.claims
        assert (back.status, back.converged, back.failure, back.message, back.balance_residual) == (
            eq.status, eq.converged, eq.failure, eq.message, eq.balance_residual)
        for name in ("q", "x", "quaternion"):
            np.testing.assert_array_equal(getattr(back, name), getattr(eq, name))
    assert softpinch.stability(pickle.loads(pickle.dumps(eq))).as_dict() == st.as_dict()
    for back in round_trips(st):
        assert repr(back) == repr(st) and back.as_dict() == st.as_dict()
        assert (back.verdict, back.spectral_abscissa, back.equilibrium_status) == (
            st.verdict, st.spectral_abscissa, st.equilibrium_status)
        assert back.spin_mode == st.spin_mode and back.equilibrium == st.equilibrium
        for name in ("jacobian", "eigenvalues", "eigenvectors"):
            np.testing.assert_array_equal(getattr(back, name), getattr(st, name))
        assert_same_columns(back.sweep("c_phi", [1e-3, 3e-3]), sweep)  # the model is made again


def test_a_branch_keeps_its_rows_and_saves_the_same_files(tmp_path):
    b = softpinch.continuation("paper", param="k", start=3e5, stop=2.9e5)
    b.save(tmp_path / "original", plot=False)
    for k, back in enumerate(round_trips(b)):
        assert repr(back) == repr(b) and (back.status, back.message, back.end) == (b.status, b.message, b.end)
        assert_same_columns(back.points, b.points)
        assert back.special_points == b.special_points
        assert back.to_pandas().equals(b.to_pandas())
        back.save(tmp_path / str(k), plot=False)  # unpickled: the branch is run again, to the bit
        for name in ("branch.csv", "special_points.csv", "branch_eigenvalues.csv"):
            assert (tmp_path / str(k) / name).read_bytes() == (tmp_path / "original" / name).read_bytes(), name


def test_a_study_keeps_its_design_and_folder(tmp_path, small_study):
    st = softpinch.study(small_study, out=tmp_path / "s", plot=False)
    for back in round_trips(st):
        assert repr(back) == repr(st) and (back.name, back.dir, back.images) == (st.name, st.dir, st.images)
        assert_same_columns(back.samples, st.samples)
        assert back.summary == st.summary
        assert_same_run(back.replay(2), st.replay(2))
    state = st.__getstate__()
    small_study.write_text(small_study.read_text().replace("values = [0.0, 1e-3]", "values = [0.0, 5e-3]"))
    with pytest.raises(softpinch.InputError, match="the study file or its scenario changed"):
        softpinch.Study.__new__(softpinch.Study).__setstate__(state)


def test_a_state_of_another_class_or_cut_short_is_refused():
    run = softpinch.simulate("paper", t_end=0.01)
    state = run.__getstate__()
    assert isinstance(state, bytes) and state.startswith(f"softpinch {softpinch.__version__} Run\n".encode())
    with pytest.raises(softpinch.InputError, match="a pickled Equilibrium of 'softpinch .* Run'"):
        softpinch.Equilibrium.__new__(softpinch.Equilibrium).__setstate__(state)
    for bad in (state[:-3], state + b"\0"):
        with pytest.raises(softpinch.InputError, match="cut short or damaged"):
            softpinch.Run.__new__(softpinch.Run).__setstate__(bad)


def simulate_in_a_worker(k1):
    return softpinch.simulate("paper", t_end=0.1, set={"k1": k1})


def equilibrium_in_a_worker(scenario):
    return softpinch.equilibrium(scenario)


def test_results_come_back_from_other_processes():
    context = multiprocessing.get_context("spawn")  # a fresh interpreter: nothing shared but the pickle
    with concurrent.futures.ProcessPoolExecutor(max_workers=2, mp_context=context) as pool:
        runs = list(pool.map(simulate_in_a_worker, [2e5, 3e5]))
        eq = pool.submit(equilibrium_in_a_worker, "centred").result()
    for run, k1 in zip(runs, [2e5, 3e5]):
        assert_same_run(run, simulate_in_a_worker(k1))
    assert runs[0].summary["parameters"]["k1"] == 2e5
    here = softpinch.equilibrium("centred")
    assert eq.as_dict()["x"] == here.as_dict()["x"] and eq.status == here.status
