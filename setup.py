"""The build of `pip install .` (pyproject.toml): setuptools packs python/softpinch/ and the
compiled softpinch._core, which build_ext has CMake build (the target softpinch_python alone).

The CMake build tree: $SOFTPINCH_BUILD_DIR; else build/ when it is configured (the README's
tree: what is built there is reused, nothing is built twice); else build-python/, configured
here for the module alone (Release, no tests, no benchmarks). Setuptools' own files go into
that tree too (pip/), so the source tree stays as it is.
"""

import os
import pathlib
import re
import shutil
import subprocess
import sys
import sysconfig

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


def version():
    m = re.search(r"project\(softpinch VERSION (\d+\.\d+\.\d+)", (ROOT / "CMakeLists.txt").read_text())
    return m.group(1)


def build_tree():
    if os.environ.get("SOFTPINCH_BUILD_DIR"):
        return pathlib.Path(os.environ["SOFTPINCH_BUILD_DIR"]).resolve()
    if (ROOT / "build" / "CMakeCache.txt").exists():
        return ROOT / "build"
    return ROOT / "build-python"


class CMakeBuild(build_ext):
    """softpinch._core from CMake's target softpinch_python, for this interpreter."""

    def build_extension(self, ext):
        tree = build_tree()
        if not (tree / "CMakeCache.txt").exists():
            subprocess.run(["cmake", "-S", str(ROOT), "-B", str(tree), "-DCMAKE_BUILD_TYPE=Release",
                            "-DSOFTPINCH_WITH_PYTHON=ON", f"-DPython3_EXECUTABLE={sys.executable}",
                            "-DSOFTPINCH_BUILD_TESTS=OFF", "-DSOFTPINCH_BUILD_BENCHMARKS=OFF"], check=True)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", "2")
        subprocess.run(["cmake", "--build", str(tree), "--target", "softpinch_python", "-j", jobs], check=True)
        built = tree / "python" / "softpinch" / ("_core" + sysconfig.get_config_var("EXT_SUFFIX"))
        if not built.exists():
            found = sorted(p.name for p in (tree / "python" / "softpinch").glob("_core*"))
            sys.exit(f"softpinch: {tree} holds the module for another Python ({', '.join(found) or 'none'}), "
                     f"not for {sys.executable}; set SOFTPINCH_BUILD_DIR to a folder of its own")
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, target)


setuptools_files = build_tree() / "pip"
setuptools_files.mkdir(parents=True, exist_ok=True)
setuptools_files = str(setuptools_files)
setup(
    version=version(),
    packages=["softpinch"],
    package_dir={"softpinch": "python/softpinch"},
    package_data={"softpinch": ["__init__.pyi", "py.typed"]},
    ext_modules=[Extension("softpinch._core", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": setuptools_files}, "egg_info": {"egg_base": setuptools_files}},
)
