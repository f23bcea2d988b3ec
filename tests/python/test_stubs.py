"""The type stubs (python/softpinch/__init__.pyi) are what python/make_stubs.py writes from the
built module, so an IDE sees every function and class as they are; they parse, and the
package carries them with PEP 561's py.typed."""

import ast
import os
import pathlib
import subprocess
import sys

import softpinch

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_the_stubs_are_the_modules():
    written = subprocess.run([sys.executable, str(ROOT / "python/make_stubs.py")], capture_output=True, text=True,
                             env=os.environ, check=True).stdout
    committed = (ROOT / "python/softpinch/__init__.pyi").read_text()
    assert written == committed, "run python/make_stubs.py python/softpinch/__init__.pyi after changing the module"
    tree = ast.parse(committed)
    names = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    assert set(softpinch.__all__) <= names, set(softpinch.__all__) - names


def test_the_package_carries_them():
    package = pathlib.Path(softpinch.__file__).parent
    assert (package / "__init__.pyi").read_text() == (ROOT / "python/softpinch/__init__.pyi").read_text()
    assert (package / "py.typed").exists()
