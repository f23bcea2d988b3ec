"""softpinch: stability analysis and parameter study of 3-D pinching by two robot fingers
with soft hemispherical tips, from Python.

Every function calls the same library as the `softpinch` command (softpinch::app) and
returns numpy arrays and dicts; the numbers are the command's. The C++ work runs with the
GIL released, and Ctrl-C raises KeyboardInterrupt within a second at any stage.

    import softpinch
    run = softpinch.simulate("paper", t_end=6)
    run.trajectory["dx1"]                      # numpy array, one value per sample
    eq = softpinch.equilibrium("paper")
    softpinch.stability(eq).hopf("c_phi")      # the Hopf point c_phi* of the spin mode

Functions: parameters, parameter_info, desired_compression, simulate, equilibrium,
stability, continuation, study, track, view. Classes: Run, Equilibrium, Stability, Branch, Study.
Errors: InputError (a ValueError) for bad input, OSError for files; an analysis that does
not converge returns its status. docs/python.md describes every function.
"""

from ._core import (  # noqa: F401
    __version__,
    InputError,
    Run,
    Equilibrium,
    Stability,
    Branch,
    Study,
    parameters,
    parameter_info,
    desired_compression,
    simulate,
    equilibrium,
    stability,
    continuation,
    study,
    track,
    view,
)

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
    "view",
]

for _name in __all__:  # shown as softpinch.NAME, not softpinch._core.NAME
    try:
        globals()[_name].__module__ = __name__
    except (AttributeError, TypeError):
        pass
del _name
