"""The compiled functions' signatures, for inspect.signature and the IDE, and their type
errors in one line naming the argument and what it allows (pybind11's own message lists
every overload over several lines and names no argument)."""

import ast
import functools
import inspect
import numbers
import os
import re

# What each annotation in pybind11's signature line allows, and how to say it.
_KINDS = {
    "float": (lambda v: isinstance(v, numbers.Real) and not isinstance(v, bool), "a number"),
    "int": (lambda v: isinstance(v, numbers.Integral) and not isinstance(v, bool), "a whole number"),
    "bool": (lambda v: isinstance(v, bool) or type(v).__name__ == "bool_", "True or False"),
    "str": (lambda v: isinstance(v, str), "a str"),
    "os.PathLike": (lambda v: isinstance(v, (str, os.PathLike)), "a path (a str or an os.PathLike)"),
    "object": (lambda v: True, "anything"),
}


def _split_top_level(text):
    """TEXT split at the commas outside brackets and quotes."""
    parts, depth, quote, start = [], 0, None, 0
    for i, c in enumerate(text):
        if quote:
            quote = None if c == quote else quote
        elif c in "'\"":
            quote = c
        elif c in "[(":
            depth += 1
        elif c in "])":
            depth -= 1
        elif c == "," and depth == 0:
            parts.append(text[start:i].strip())
            start = i + 1
    if text[start:].strip():
        parts.append(text[start:].strip())
    return parts


def _parameters(doc):
    """[(name, annotation, default or inspect.Parameter.empty)] from the first line of a
    pybind11 docstring, "f(a: T = d, ...) -> R"."""
    match = re.match(r"\w+\((.*)\)\s*->", doc.splitlines()[0]) if doc else None
    if not match:
        return None
    out = []
    for part in _split_top_level(match.group(1)):
        name, _, rest = part.partition(":")
        annotation, _, default = rest.partition("=")
        try:
            value = ast.literal_eval(default.strip()) if default else inspect.Parameter.empty
        except (ValueError, SyntaxError):
            value = default.strip()
        out.append((name.strip(), annotation.strip(), value))
    return out


def _allows(annotation, value):
    """Whether VALUE is of ANNOTATION (Optional[X] takes None too), and how to say what is."""
    optional = re.fullmatch(r"Optional\[(.*)\]", annotation)
    base = optional.group(1) if optional else annotation
    check, words = _KINDS.get(base, (lambda v: True, base))
    return (value is None and optional is not None) or check(value), words + (" or None" if optional else "")


def _signature(parameters):
    params, keyword_only = [], False
    for name, _, default in parameters:
        # A required parameter after defaulted ones can only be passed by name in a signature.
        keyword_only = keyword_only or (default is inspect.Parameter.empty and params and
                                        params[-1].default is not inspect.Parameter.empty)
        kind = inspect.Parameter.KEYWORD_ONLY if keyword_only else inspect.Parameter.POSITIONAL_OR_KEYWORD
        params.append(inspect.Parameter(name, kind, default=default))
    return inspect.Signature(params)


def checked(function, public_name):
    """FUNCTION (a compiled function) with its signature and one-line type errors."""
    parameters = _parameters(function.__doc__)
    if parameters is None:
        return function

    @functools.wraps(function)
    def call(*args, **kwargs):
        try:
            return function(*args, **kwargs)
        except TypeError as e:
            if "incompatible function arguments" not in str(e):
                raise
            given = dict(zip((p[0] for p in parameters), args))
            given.update(kwargs)
            for name, annotation, _ in parameters:
                if name in given:
                    ok, words = _allows(annotation, given[name])
                    if not ok:
                        raise TypeError(f"softpinch.{public_name}: {name} = {given[name]!r:.60}: allowed is {words}") \
                            from None
            missing = [p[0] for p in parameters if p[2] is inspect.Parameter.empty and p[0] not in given]
            if missing:
                raise TypeError(f"softpinch.{public_name}: {missing[0]} is required") from None
            unknown = [k for k in kwargs if k not in {p[0] for p in parameters}]
            if unknown:
                raise TypeError(f"softpinch.{public_name}: no argument {unknown[0]!r}; allowed are "
                                + ", ".join(p[0] for p in parameters)) from None
            raise TypeError(f"softpinch.{public_name}: the arguments do not fit {function.__doc__.splitlines()[0]}") \
                from None

    call.__signature__ = _signature(parameters)
    return call
