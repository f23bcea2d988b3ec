#!/usr/bin/env bash
# Installs the build and run dependencies of softpinch from Debian 12's packages.
#   scripts/install-deps.sh          everything: the tests, the benchmarks, MPI, the viewer, Python
#   scripts/install-deps.sh --main   only what the main job needs (README's first command):
#                                    the compiler, the libraries of the `softpinch` command,
#                                    GoogleTest and Google Benchmark (the default configure
#                                    looks for them) and gnuplot for its picture
# The rest is optional at configure time (found when there, looked for again at every
# configure), so a tree configured after --main builds all of it once the full run installed it.
set -euo pipefail
main_only=false
case "${1:-}" in
  "") ;;
  --main) main_only=true ;;
  *) echo "usage: scripts/install-deps.sh [--main]" >&2; exit 2 ;;
esac
as_root=()
if [ "$(id -u)" -ne 0 ]; then as_root=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
apt_install() { "${as_root[@]}" apt-get install -y -qq --no-install-recommends "$@"; }
"${as_root[@]}" apt-get update -qq
apt_install cmake g++ make pkg-config git \
  libeigen3-dev libgtest-dev libgmock-dev libbenchmark-dev \
  libtomlplusplus-dev libcli11-dev nlohmann-json3-dev \
  coinor-libipopt-dev libnlopt-cxx-dev \
  gnuplot-nox
if "$main_only"; then exit 0; fi
# The work-precision benchmark program against Boost.Odeint and SUNDIALS CVODE.
apt_install libboost-dev libsundials-dev
# Studies across MPI ranks (softpinch study under mpirun; CMake option SOFTPINCH_WITH_MPI):
# Open MPI. Without it softpinch builds and runs as before, on one machine.
apt_install libopenmpi-dev openmpi-bin
# The 3-D viewer (viewer/): Node.js and npm build its page from the npm packages pinned in
# viewer/package-lock.json (three.js; fetched from the npm registry by the build), and its
# browser test drives Debian's Chromium, headless. A Node.js that brings its own npm is
# used as it is (Debian's npm conflicts with such a nodejs).
apt_install ca-certificates
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  apt_install nodejs npm
fi
apt_install chromium fonts-dejavu-core
# The Python module (python/; CMake option SOFTPINCH_WITH_PYTHON) for Debian's interpreter,
# its tests (pytest) and the example notebook run headless (nbclient, ipykernel, matplotlib,
# pandas); tqdm draws a study's progress bar; `pip install .` (pyproject.toml) into a
# virtual environment with Debian's setuptools and wheel as the build backend.
apt_install python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest \
  python3-pandas python3-matplotlib python3-nbclient python3-ipykernel python3-tqdm \
  python3-venv python3-pip python3-setuptools python3-wheel
