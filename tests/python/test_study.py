"""softpinch.study against `softpinch study`: the same rows, for any number of threads; the
folder rules (resume, another design refused, fresh); the replay of one sample."""

import csv

import numpy as np
import pytest

import softpinch
from conftest import cli, read_json


def test_the_rows_equal_the_commands_for_any_thread_count(tmp_path, small_study):
    cli("study", small_study, "--threads", "2", "--no-plot", "--quiet", "--out", tmp_path / "cli")
    one = softpinch.study(str(small_study), threads=1, out=tmp_path / "one", plot=False)
    two = softpinch.study(str(small_study), threads=2, out=tmp_path / "two", plot=False)
    expected = (tmp_path / "cli/samples.csv").read_bytes()
    assert (tmp_path / "one/samples.csv").read_bytes() == expected
    assert (tmp_path / "two/samples.csv").read_bytes() == expected
    s = two.samples
    assert list(s["sample"]) == [0, 1, 2, 3] and s["sample"].dtype == np.int64
    assert s["c_phi"].dtype == np.float64 and s["status"].dtype == object
    assert set(s["status"]) <= {"held", "contact_lost", "tip_crushed", "off_face", "past_rim", "failed"}
    summary = two.summary
    assert summary["statistics"] == read_json(tmp_path / "cli/study.json")["statistics"]
    df = two.to_pandas()
    assert list(df.columns) == list(s) and len(df) == 4


def test_the_folder_rules(tmp_path, small_study):
    out = tmp_path / "study"
    first = softpinch.study(str(small_study), out=out, plot=False)
    again = softpinch.study(str(small_study), out=out, plot=False)  # finished: nothing evaluated again
    assert again.samples["t_stop"].tolist() == first.samples["t_stop"].tolist()
    other = tmp_path / "other.toml"
    other.write_text(small_study.read_text().replace("values = [0.0, 1e-3]", "values = [0.0, 2e-3]"))
    with pytest.raises(softpinch.InputError, match="another"):
        softpinch.study(str(other), out=out, plot=False)
    fresh = softpinch.study(str(other), out=out, plot=False, fresh=True)
    assert fresh.samples["c_phi"].tolist() == [0.0, 0.0, 2e-3, 2e-3]
    with pytest.raises(softpinch.InputError):
        softpinch.study("no_such_study")
    with pytest.raises(softpinch.InputError, match="threads"):
        softpinch.study(str(small_study), threads=0, out=out)


def test_the_replay_ends_where_the_row_ends(tmp_path, small_study):
    st = softpinch.study(str(small_study), out=tmp_path, plot=True)
    assert st.images and all(p.endswith(".png") for p in map(str, st.images))
    run = st.replay(3)
    row = {k: v[3] for k, v in st.samples.items()}
    assert run.status == row["status"]
    assert run.t_stop == row["t_stop"]
    assert run.summary["final"]["dx"][0] == row["dx1"]
    with pytest.raises(softpinch.InputError, match="sample 4"):
        st.replay(4)


def test_threads_beyond_the_commands_bound_are_refused_before_any_work(small_study, tmp_path):
    out = tmp_path / "huge"
    with pytest.raises(softpinch.InputError, match="4096"):
        softpinch.study(str(small_study), threads=10**6, out=out, plot=False)
    assert not out.exists()


SENSITIVITY_STUDY = """\
scenario = "paper"
[set]
t_end = 0.3
spin_rate0 = 5.0
[sensitivity]
method = "sobol"
samples = 4
seed = 3
outputs = ["held", "spin_rms_final"]
bootstrap = 50
[[sensitivity.input]]
name = "f_d"
low = 0.8
high = 1.2
[[sensitivity.input]]
name = "c_phi"
low = 1e-4
high = 1e-3
"""


def test_sensitivity_indices_as_a_data_frame(tmp_path):
    pytest.importorskip("pandas")
    study_file = tmp_path / "sens.toml"
    study_file.write_text(SENSITIVITY_STUDY)
    st = softpinch.study(study_file, out=tmp_path / "sens", plot=False)
    df = st.sensitivity()
    with open(tmp_path / "sens" / "sensitivity.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(df) == len(rows) == 4  # 2 outputs x 2 inputs
    assert list(df["output"]) == [r["output"] for r in rows]
    assert list(df["input"]) == [r["input"] for r in rows]
    assert df["n_used"].dtype == np.int64
    for column in ("S1", "S1_low", "ST", "ST_high"):
        want = np.array([float(r[column]) if r[column] else np.nan for r in rows])
        np.testing.assert_array_equal(df[column].to_numpy(), want, err_msg=column)  # NaN where the file is empty
    assert np.isfinite(df["S1"]).any()
    grid = tmp_path / "grid.toml"
    grid.write_text('scenario = "paper"\n[set]\nt_end = 0.1\n[[axis]]\nname = "c_phi"\nvalues = [0.0]\n')
    plain = softpinch.study(grid, out=tmp_path / "plain", plot=False)
    with pytest.raises(softpinch.InputError, match="no \\[sensitivity\\]"):
        plain.sensitivity()


def test_the_cost_limits_are_keywords_checked_before_any_work(tmp_path, small_study):
    out = tmp_path / "limited"
    with pytest.raises(softpinch.InputError, match="more than the limit of 3"):
        softpinch.study(small_study, out=out, plot=False, max_samples=3)
    with pytest.raises(softpinch.InputError, match="integration steps"):
        softpinch.study(small_study, out=out, plot=False, max_steps=10)
    assert not out.exists()
    assert softpinch.study(small_study, out=out, plot=False, max_samples=4).samples["sample"].size == 4


def test_progress_is_a_callable_the_commands_line_or_a_bar(tmp_path, small_study, capfd):
    calls = []
    st = softpinch.study(small_study, out=tmp_path / "a", plot=False, progress=lambda *a: calls.append(a))
    assert calls, "the callable was never called"
    done, total, rate = calls[-1]
    assert done == total == len(st.samples["sample"]) and rate >= 0
    assert [c[0] for c in calls] == sorted(c[0] for c in calls)

    def enough(done, total, rate):
        raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):  # what the callable raises stops the study
        softpinch.study(small_study, out=tmp_path / "b", plot=False, progress=enough)
    with pytest.raises(softpinch.InputError, match="progress 3: allowed is True, False or a callable"):
        softpinch.study(small_study, out=tmp_path / "c", plot=False, progress=3)
    capfd.readouterr()
    softpinch.study(small_study, out=tmp_path / "d", plot=False, progress="stderr")
    assert "study" in capfd.readouterr().err  # the command's progress line
    pytest.importorskip("tqdm")
    softpinch.study(small_study, out=tmp_path / "e", plot=False, progress=True)
    assert "4/4" in capfd.readouterr().err  # tqdm's bar, outside a notebook on stderr


def test_every_field_of_a_row_is_verified_and_silent_acceptances_are_refused(tmp_path, small_study):
    out = tmp_path / "fields"
    softpinch.study(small_study, out=out, plot=False)
    rows = (out / "samples.csv").read_text()
    first = rows.split("\n")[1]
    (out / "samples.csv").write_text(rows.replace(first, first.replace(",held,", ",banana,", 1)
                                                  if ",held," in first else first.replace(",failed,", ",banana,", 1)))
    # Read back on resume, with the file, row and column named.
    with pytest.raises(softpinch.InputError, match="samples.csv:2: sample 0, column status = 'banana'"):
        softpinch.study(small_study, out=out, plot=False)
    # A quoted number or boolean in [set] is a string, refused as a scenario file refuses it.
    quoted = tmp_path / "quoted.toml"
    quoted.write_text(small_study.read_text().replace("[set]\n", '[set]\nk1 = "3e5"\n'))
    with pytest.raises(softpinch.InputError, match='k1 = "3e5": allowed is a finite number > 0'):
        softpinch.study(quoted, out=tmp_path / "quoted", plot=False)
    assert not (tmp_path / "quoted").exists()
    # Every sample failed before its run: said so, instead of a map that cannot be drawn.
    failing = tmp_path / "failing.toml"
    failing.write_text('[set]\nt_end = 1.0\nmethod = "dopri5"\nc_phi = 1e5\n[[axis]]\nname = "k1"\n'
                       'values = [1e5, 2e5]\n')
    with pytest.raises(softpinch.InputError, match="every one of the 2 samples failed \\(bad_input 2\\)"):
        softpinch.study(failing, out=tmp_path / "failing", plot=True)
    assert (tmp_path / "failing" / "samples.csv").exists() and not (tmp_path / "failing" / "map.gp").exists()


def test_other_outputs_bootstrap_and_confidence_are_recomputed_from_the_rows(tmp_path):
    # The design's hash and its record check leave them out: the same folder, the rows reused.
    study_file = tmp_path / "sens.toml"
    study_file.write_text(SENSITIVITY_STUDY)
    out = tmp_path / "sens"
    softpinch.study(study_file, out=out, plot=False)
    rows = (out / "samples.csv").read_bytes()
    study_file.write_text(SENSITIVITY_STUDY.replace('["held", "spin_rms_final"]', '["held"]')
                          .replace("bootstrap = 50", "bootstrap = 20\nconfidence = 0.9"))
    softpinch.study(study_file, out=out, plot=False)
    assert (out / "samples.csv").read_bytes() == rows
    s = read_json(out / "sensitivity.json")
    assert (s["bootstrap"], s["confidence"], list(s["outputs"])) == (20, 0.9, ["held"])
