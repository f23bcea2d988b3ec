#!/usr/bin/env bash
# The orbit solves behind reports/spin_fate.md ("Periodic orbits and Floquet multipliers"), and
# the family track that their energy loss is compared with.
#   scripts/spin_fate/run-orbits.sh EXE DIR
# Takes about 15 s on one core.
set -euo pipefail
exe=${1:?usage: run-orbits.sh EXE DIR}
dir=${2:?usage: run-orbits.sh EXE DIR}
mkdir -p "$dir"
"$exe" orbit paper --set c_phi=0 --out "$dir/paper" --quiet
"$exe" orbit paper --set c_phi=0 --from-simulation 1000 --out "$dir/t1000" --quiet
"$exe" orbit paper --set c_phi=0 --amplitude 0.05 --out "$dir/small" --quiet
"$exe" orbit paper --set c_phi=4.552e-8 --amplitude 0.05 --out "$dir/hopf" --quiet
"$exe" track paper --set c_phi=0 --t-end 1300 --window 100 --out "$dir/track1300" --quiet
