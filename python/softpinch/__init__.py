"""softpinch: stability analysis and parameter study of 3-D pinching by two robot fingers
with soft hemispherical tips, from Python.

Every function calls the same library as the `softpinch` command (softpinch::app) and
returns numpy arrays and dicts; the numbers are the command's. The C++ work runs with the
GIL released, and Ctrl-C raises KeyboardInterrupt within a second at any stage (of a call on
the main thread; softpinch.stop() stops calls in other threads).

    import softpinch
    run = softpinch.simulate("paper", t_end=6)
    run.trajectory["dx1"]                      # numpy array, one value per sample
    eq = softpinch.equilibrium("paper")
    softpinch.stability(eq).hopf("c_phi")      # the Hopf point c_phi* of the spin mode

Functions: parameters, parameter_info, desired_compression, simulate, equilibrium,
stability, continuation, study, track, orbit, view, stop. Classes: Run, Equilibrium, Stability, Branch, Study.
Errors: InputError (a ValueError) for bad input, OSError for files; an analysis that does
not converge returns its status. docs/python.md describes every function.
"""

from . import _core
from ._arguments import checked
from ._core import (  # noqa: F401
    __version__,
    InputError,
    Run,
    Equilibrium,
    Stability,
    Branch,
    Study,
)

# The compiled functions with their signatures (inspect.signature) and one-line type errors.
parameters = checked(_core.parameters, "parameters")
parameter_info = checked(_core.parameter_info, "parameter_info")
desired_compression = checked(_core.desired_compression, "desired_compression")
simulate = checked(_core.simulate, "simulate")
equilibrium = checked(_core.equilibrium, "equilibrium")
stability = checked(_core.stability, "stability")
continuation = checked(_core.continuation, "continuation")
track = checked(_core.track, "track")
orbit = checked(_core.orbit, "orbit")
view = checked(_core.view, "view")
stop = checked(_core.stop, "stop")
_study = checked(_core.study, "study")

__all__ = [
    "InputError",
    "Run",
    "Equilibrium",
    "Stability",
    "Branch",
    "Study",
    "parameters",
    "parameter_info",
    "desired_compression",
    "simulate",
    "equilibrium",
    "stability",
    "continuation",
    "study",
    "track",
    "orbit",
    "view",
    "stop",
]


def _tqdm_bar():
    """A callable(done, total, rate) that draws a tqdm bar (tqdm.auto: a widget in a
    notebook, a text bar elsewhere), or None when tqdm is not installed."""
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    bar = None

    def update(done, total, rate):
        nonlocal bar
        if bar is None:
            bar = tqdm(total=total, unit="sample", desc="study", initial=done)
        bar.n = done
        bar.set_postfix_str(f"{rate:.3g} samples/s", refresh=True)
        if done == total:
            bar.close()

    return update


def study(study, set=None, threads=None, out=None, fresh=False, plot=True, progress=False, max_samples=None,
          max_steps=None):
    if progress is True:
        progress = _tqdm_bar() or True
    elif isinstance(progress, str) and progress == "stderr":
        progress = True
    return _study(study, set, threads, out, fresh, plot, progress, max_samples, max_steps)


study.__doc__ = _study.__doc__

for _name in __all__:  # shown as softpinch.NAME, not softpinch._core.NAME
    try:
        globals()[_name].__module__ = __name__
    except (AttributeError, TypeError):
        pass
del _name
