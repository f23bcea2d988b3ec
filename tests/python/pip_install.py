"""`pip install .` as a user runs it: into a new virtual environment with the system's
packages, offline, without build isolation (Debian's setuptools builds), reusing the build
tree BUILD_DIR; then the installed package, not the build tree's, imports and computes.

    python3 pip_install.py SOURCE_DIR BUILD_DIR WORK_DIR
"""

import os
import pathlib
import shutil
import subprocess
import sys

source, build, work = (pathlib.Path(a).resolve() for a in sys.argv[1:4])
shutil.rmtree(work, ignore_errors=True)
venv = work / "venv"
subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)], check=True)
python = venv / "bin" / "python"
env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}  # nothing from the build tree
env["SOFTPINCH_BUILD_DIR"] = str(build)
subprocess.run([str(python), "-m", "pip", "install", "--no-build-isolation", "--no-index", "--quiet", str(source)],
               check=True, env=env, cwd=work)
check = """
import pathlib, sys
import softpinch
package = pathlib.Path(softpinch.__file__).parent
assert package.is_relative_to(sys.prefix) and sys.prefix != sys.base_prefix, (softpinch.__file__, sys.prefix)
assert (package / "py.typed").exists() and (package / "__init__.pyi").exists()
run = softpinch.simulate("paper", t_end=0.05)
assert run.status == "held" and len(run.trajectory["t"]) > 1, run
from importlib.metadata import version
assert version("softpinch") == softpinch.__version__, version("softpinch")
print("installed", softpinch.__version__, "in", package)
"""
subprocess.run([str(python), "-c", check], check=True, env=env, cwd=work)
shutil.rmtree(work)
