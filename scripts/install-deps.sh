#!/usr/bin/env bash
# Installs every build and run dependency of softpinch from Debian 12's packages.
set -euo pipefail
as_root=()
if [ "$(id -u)" -ne 0 ]; then as_root=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -qq
"${as_root[@]}" apt-get install -y -qq --no-install-recommends \
  cmake g++ make pkg-config git ca-certificates \
  libeigen3-dev libgtest-dev libgmock-dev libbenchmark-dev \
  libtomlplusplus-dev libcli11-dev nlohmann-json3-dev \
  coinor-libipopt-dev libnlopt-cxx-dev \
  libboost-dev libsundials-dev \
  gnuplot-nox
# Studies across MPI ranks (softpinch study under mpirun; CMake option SOFTPINCH_WITH_MPI):
# Open MPI. Without it softpinch builds and runs as before, on one machine.
"${as_root[@]}" apt-get install -y -qq --no-install-recommends libopenmpi-dev openmpi-bin
# The 3-D viewer (viewer/): Node.js and npm build its page from the npm packages pinned in
# viewer/package-lock.json (three.js; fetched from the npm registry by the build), and its
# browser test drives Debian's Chromium, headless. A Node.js that brings its own npm is
# used as it is (Debian's npm conflicts with such a nodejs).
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  "${as_root[@]}" apt-get install -y -qq --no-install-recommends nodejs npm
fi
"${as_root[@]}" apt-get install -y -qq --no-install-recommends chromium fonts-dejavu-core
# The Python module (python/; CMake option SOFTPINCH_WITH_PYTHON) for Debian's interpreter,
# its tests (pytest) and the example notebook run headless (nbclient, ipykernel, matplotlib,
# pandas); tqdm draws a study's progress bar.
"${as_root[@]}" apt-get install -y -qq --no-install-recommends \
  python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest \
  python3-pandas python3-matplotlib python3-nbclient python3-ipykernel python3-tqdm
