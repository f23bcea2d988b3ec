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
  gnuplot-nox
