"""The GIL is released while C++ computes: Python threads run beside a simulation and a study,
and two simulations in two threads give the results of one."""

import threading
import time

import softpinch


def test_python_runs_beside_a_simulation():
    ticks = 0
    done = threading.Event()

    def count():
        nonlocal ticks
        while not done.is_set():
            ticks += 1
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    time.sleep(0.05)
    before, t0 = ticks, time.perf_counter()
    run = softpinch.simulate("paper", t_end=300.0, dt_out=0.1)
    during, elapsed = ticks - before, time.perf_counter() - t0
    done.set()
    t.join()
    assert run.status == "held"
    # Had the call held the GIL, the counter could not have moved while it ran (a tick is
    # a 1 ms sleep; a fifth of the possible ticks leaves room for a loaded machine).
    assert elapsed > 0.02 and during >= max(5, 0.2 * elapsed / 0.001), (during, elapsed)


def test_calls_from_threads_give_the_same_results(tmp_path, small_study):
    ref = softpinch.simulate("paper", t_end=1.0).trajectory["dx1"]
    out = {}

    def work(k):
        out[k] = softpinch.simulate("paper", t_end=1.0).trajectory["dx1"]

    threads = [threading.Thread(target=work, args=(k,)) for k in range(3)]
    study = threading.Thread(target=lambda: out.setdefault(
        "study", softpinch.study(str(small_study), threads=1, out=tmp_path, plot=False)))
    for t in threads + [study]:
        t.start()
    for t in threads + [study]:
        t.join()
    for k in range(3):
        assert (out[k] == ref).all()
    assert len(out["study"].samples["sample"]) == 4
