"""softpinch.simulate against `softpinch simulate`: the same files byte for byte, the arrays
the unrounded values of the file's numbers, statuses returned rather than raised."""

import math
import shutil

import numpy as np
import pytest

import softpinch
from conftest import TEST_SCENARIOS, cli, read_json, without


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [[float(v) for v in line.strip().split(",")] for line in f]
    return header, np.array(rows)


@pytest.mark.parametrize("method", [None, "dop853", "ros34pw2"])
def test_the_run_equals_the_commands(tmp_path, method):
    args = ["simulate", "paper", "--t-end", "0.6", "--dt-out", "0.01", "--no-plot", "--out", tmp_path / "cli"]
    if method:
        args += ["--set", f"method={method}"]
    cli(*args)
    run = softpinch.simulate("paper", t_end=0.6, dt_out=0.01, method=method)
    assert run.status == "held" and run.t_stop == 0.6
    run.save(tmp_path / "py", plot=False)
    # The same bytes: trajectory.csv, and summary.json but for the wall-clock time.
    assert (tmp_path / "py/trajectory.csv").read_bytes() == (tmp_path / "cli/trajectory.csv").read_bytes()
    s_cli, s_py = read_json(tmp_path / "cli/summary.json"), read_json(tmp_path / "py/summary.json")
    assert without(s_py, "wall_seconds") == without(s_cli, "wall_seconds")
    assert run.summary == s_py
    # The arrays: the file's columns, in order, unrounded (t to 9 digits, the rest to 12).
    header, rows = read_csv(tmp_path / "cli/trajectory.csv")
    assert list(run.trajectory) == header
    for k, (name, values) in enumerate(run.trajectory.items()):
        assert values.dtype == np.float64 and values.shape == (rows.shape[0],)
        digits = 9 if name == "t" else 12
        rounded = np.array([float(f"{v:.{digits}g}") for v in values])
        np.testing.assert_array_equal(rounded, rows[:, k], err_msg=name)
    assert run.trajectory["dx1"][-1] == run.summary["final"]["dx"][0]


def test_a_stiff_run_says_which_methods_it_took():
    # c_phi = 10: auto hands the transient to RODAS4 and the slow motion to ROS34PW2.
    run = softpinch.simulate("paper", t_end=3.0, dt_out=0.1, set={"c_phi": 10})
    integrator = run.summary["integrator"]
    assert integrator["method_used"] == "dopri5+rodas4+ros34pw2"
    assert [s["to"] for s in integrator["switches"]][:2] == ["rodas4", "ros34pw2"]
    assert integrator["switch_count"] == len(integrator["switches"])
    assert integrator["stiff_steps"] > 0 and integrator["ros34pw2_steps"] > 0


def test_a_failed_grasp_is_a_status_not_an_error():
    run = softpinch.simulate(f"{TEST_SCENARIOS}/contact_lost.toml")
    assert run.status == "contact_lost"
    assert run.t_stop < run.summary["parameters"]["t_end"]
    assert run.summary["status"] == "contact_lost"
    assert math.isclose(run.trajectory["t"][-1], run.t_stop)


def test_the_picture_and_the_view(tmp_path):
    run = softpinch.simulate("paper", t_end=0.2)
    run.save(tmp_path, plot=True, view=True)
    if shutil.which("gnuplot"):
        assert (tmp_path / "transients.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # The page carries this run: its data block holds the run's own end time.
    page = (tmp_path / "view.html").read_text()
    data = page.split('<script id="softpinch-data" type="application/json">', 1)[1].split("</script>", 1)[0]
    assert '"t_end":0.2' in data
    out = softpinch.view(tmp_path, out=tmp_path / "again.html")
    assert out.endswith("again.html") and (tmp_path / "again.html").read_text() == page


def test_options_are_checked_as_the_command_checks_them(tmp_path):
    with pytest.raises(softpinch.InputError, match="t_end"):
        softpinch.simulate(t_end=-1.0)
    with pytest.raises(softpinch.InputError, match="method"):
        softpinch.simulate(method="euler")
    with pytest.raises(softpinch.InputError, match="max_steps"):
        softpinch.simulate(t_end=1e6, dt_out=1e3, max_steps=10)
    (tmp_path / "a_file").write_text("x")
    run = softpinch.simulate(t_end=0.01)
    with pytest.raises(OSError):
        run.save(tmp_path / "a_file", plot=False)
    with pytest.raises(softpinch.InputError):
        softpinch.view(tmp_path / "no_such_run")


def test_the_trajectory_is_built_once_and_read_only():
    run = softpinch.simulate("paper", t_end=0.2)
    first = run.trajectory
    assert run.trajectory is first  # not rebuilt on every access
    assert not first["dx1"].flags.writeable
    with pytest.raises(ValueError):
        first["dx1"][0] = 1.0
    assert first["dx1"][-1] == run.summary["final"]["dx"][0]


def test_the_trajectory_as_a_data_frame():
    pd = pytest.importorskip("pandas")
    run = softpinch.simulate("paper", t_end=0.2)
    df = run.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == list(run.trajectory) and len(df) == len(run.trajectory["t"])
    assert (df["dx1"].to_numpy() == run.trajectory["dx1"]).all()
    df.loc[0, "dx1"] = -1.0  # a copy: the run's own arrays stay as they were
    assert run.trajectory["dx1"][0] != -1.0


def test_messages_name_the_keywords_and_os_errors_carry_their_errno(tmp_path):
    import errno
    with pytest.raises(softpinch.InputError) as e:
        softpinch.simulate(t_end=2500)  # 1.25e6 samples, more than the limit
    assert "max_rows" in str(e.value) and "t_end" in str(e.value) and "--" not in str(e.value), str(e.value)
    with pytest.raises(softpinch.InputError, match="max_rows"):
        softpinch.simulate(t_end=1, max_rows=10)
    with pytest.raises(softpinch.InputError, match="the run is stiff"):
        softpinch.simulate(t_end=10, set={"c_phi": 1e5}, method="dopri5")
    run = softpinch.simulate(t_end=0.01)
    folder = tmp_path / "run"
    folder.mkdir()
    precious = tmp_path / "precious"
    precious.write_text("kept")
    (folder / ".softpinch.lock").symlink_to(precious)
    with pytest.raises(OSError) as e:
        run.save(folder, plot=False)
    assert e.value.errno == errno.ELOOP and e.value.filename.endswith(".softpinch.lock"), repr(e.value)
    assert precious.read_text() == "kept"
