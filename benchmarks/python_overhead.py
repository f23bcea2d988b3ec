"""The Python module's overhead on the 6 s paper run: softpinch.simulate("paper") with its
trajectory arrays, against the same library calls made from C++ (softpinch._core.
_time_simulate_in_cpp), interleaved in one process so both see the same machine.

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/python_overhead.py [ROUNDS]
"""

import statistics
import sys
import time

import softpinch
from softpinch import _core

rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 30
softpinch.simulate("paper")  # warm: the scenario file, the allocator
py, cpp = [], []
for k in range(rounds):  # interleaved, so both see the same machine
    # Alternating which goes first, so that neither always follows the other.
    if k % 2:
        cpp.extend(_core._time_simulate_in_cpp("paper", 1))  # on the worker thread, as simulate's work
    t0 = time.perf_counter()
    run = softpinch.simulate("paper")
    columns = run.trajectory
    py.append(time.perf_counter() - t0)
    if k % 2 == 0:
        cpp.extend(_core._time_simulate_in_cpp("paper", 1))
    assert len(columns["t"]) == 3001 and run.status == "held"
    # Freed outside the timing, as the C++ call's run is freed after its clock stops.
    del run, columns
# The same C++ calls on the main thread, for comparison (a block of their own: interleaved,
# they slow the calls after them).
main = _core._time_simulate_in_cpp("paper", rounds, on_calling_thread=True)


def ms(xs):
    return f"median {1e3 * statistics.median(xs):.3f} ms (min {1e3 * min(xs):.3f})"


mp, mc = statistics.median(py), statistics.median(cpp)
print(f"rounds {rounds}: python {ms(py)}; C++ on the worker thread {ms(cpp)}; C++ on the main thread {ms(main)}")
print(f"overhead of the Python call over the C++ call: {100 * (mp / mc - 1):+.2f} % (medians), "
      f"{100 * (min(py) / min(cpp) - 1):+.2f} % (minima)")
