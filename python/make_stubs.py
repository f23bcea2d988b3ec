"""Writes the type stubs of the softpinch package (softpinch/__init__.pyi) from the built
module: every public function's and class's signature as pybind11 states it, the study
wrapper's from Python. tests/python/test_stubs.py checks that the committed stubs are what
this writes, so they cannot drift from the module.

    PYTHONPATH=build/python /usr/bin/python3 python/make_stubs.py python/softpinch/__init__.pyi
"""

import inspect
import os
import re
import sys

# The built package from PYTHONPATH, not the sources beside this script.
sys.path = [p for p in sys.path if os.path.abspath(p or ".") != os.path.dirname(os.path.abspath(__file__))]
import softpinch  # noqa: E402
from softpinch._arguments import _split_top_level  # noqa: E402


def _clean(annotation):
    """pybind11's annotation as a stub's: the package's own names, typing's spellings."""
    a = annotation.replace("softpinch._core.", "")
    a = re.sub(r"numpy\.ndarray\[[^\]]*\]", "numpy.ndarray", a)
    return re.sub(r"\bobject\b", "Any", a)


def _signature_line(name, doc, method=False):
    first = (doc or "").splitlines()[0] if doc else ""
    m = re.match(r"\w+\((.*)\)\s*->\s*(.*)$", first)
    if not m:
        return None
    params = m.group(1)
    if method:
        params = re.sub(r"^self: [\w.]+(, )?", "self\\1", params)
        params = params if params.startswith("self") else "self" + (", " + params if params else "")
    ret = _clean(m.group(2))
    params = re.sub(r": ([^=,\[]+(\[[^\]]*\])?)", lambda x: ": " + _clean(x.group(1)), params)
    # A required parameter after defaulted ones is keyword-only in a stub (as in inspect's).
    parts, seen_default = [], False
    for part in _split_top_level(params):
        if "=" not in part and seen_default and part != "self" and "*" not in parts:
            parts.append("*")
        seen_default = seen_default or "=" in part
        parts.append(part)
    return f"def {name}({', '.join(parts)}) -> {ret}: ..."


def _defaults_kept(line):
    """Stubs show `= ...` for defaults, as typeshed does."""
    return re.sub(r" = ('[^']*'|\"[^\"]*\"|[^,)]+)", " = ...", line)


def stubs():
    out = ["# Written by python/make_stubs.py from the built module; do not edit by hand.",
           "import os", "from typing import Any, Callable, Dict, List, Optional, Union", "", "import numpy", ""]
    out.append("__version__: str")
    out.append("class InputError(ValueError): ...")
    out.append("")
    for name in softpinch.__all__:
        obj = getattr(softpinch, name)
        if not inspect.isclass(obj) or name == "InputError":
            continue
        out.append(f"class {name}:")
        for attr, value in sorted(vars(obj).items()):
            if attr.startswith("_"):
                continue
            if isinstance(value, property):
                m = re.search(r"->\s*(.*)$", (value.fget.__doc__ or "").splitlines()[0])
                out.append(f"    {attr}: {_clean(m.group(1)) if m else 'Any'}  # read-only")
            else:
                line = _signature_line(attr, getattr(value, "__doc__", None), method=True)
                if line:
                    out.append("    " + _defaults_kept(line))
        out.append("")
    for name in softpinch.__all__:
        obj = getattr(softpinch, name)
        if inspect.isclass(obj):
            continue
        if name == "study":  # the Python wrapper: its own signature, with progress's kinds
            out.append("def study(study: Union[str, os.PathLike], set: Any = ..., threads: Optional[int] = ..., "
                       "out: Optional[os.PathLike] = ..., fresh: bool = ..., plot: bool = ..., "
                       "progress: Union[bool, str, Callable[[int, int, float], Any]] = ..., "
                       "max_samples: Optional[float] = ..., max_steps: Optional[float] = ...) -> Study: ...")
            continue
        line = _signature_line(name, obj.__doc__)
        out.append(_defaults_kept(line) if line else f"def {name}(*args: Any, **kwargs: Any) -> Any: ...")
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    text = stubs()
    if len(sys.argv) > 1:
        with open(sys.argv[1], "w") as f:
            f.write(text)
    else:
        sys.stdout.write(text)
