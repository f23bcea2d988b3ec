#!/usr/bin/env bash
# The runs behind reports/spin_fate.md: three starts at c_phi = 0 (the paper's pose, the same
# with a larger initial spin, and the centred scenario), each simulated to 1e5 s and followed
# by its envelope to 1e6 s, and the envelope at c_phi between 0 and the paper's 1e-3.
#   scripts/spin_fate/run-tracks.sh EXE DIR
# Takes about 5 minutes on one core (the two 1e5 s simulations; the envelopes take seconds).
set -euo pipefail
exe=${1:?usage: run-tracks.sh EXE DIR}
dir=${2:?usage: run-tracks.sh EXE DIR}
mkdir -p "$dir"
starts=("paper:paper:" "spin:paper:--set spin_rate0=5" "centred:centred:")
for s in "${starts[@]}"; do
  IFS=: read -r name scenario extra <<<"$s"
  # shellcheck disable=SC2086
  "$exe" track "$scenario" --set c_phi=0 $extra --t-end 1e6 --envelope --out "$dir/${name}_envelope" --quiet
  # shellcheck disable=SC2086
  "$exe" track "$scenario" --set c_phi=0 $extra --set method=dop853 --t-end 1e5 --window 100 \
    --out "$dir/${name}_simulation" --quiet
done
"$exe" track paper --set c_phi=0 --t-end 1e6 --envelope --tolerance 0.005 --out "$dir/paper_envelope_fine" --quiet
for c in 1e-8 1e-3; do
  "$exe" track paper --set c_phi=$c --t-end 1e5 --envelope --out "$dir/paper_envelope_c$c" --quiet
done
