#!/usr/bin/env bash
# Runs every softpinch command over the shipped scenarios and studies (every method and the
# main options), each into its own folder under OUT, with its stdout, stderr and exit code.
# scripts/golden/compare-outputs.py then compares two such folders number by number:
#
#   scripts/golden/run-commands.sh OLD/softpinch out-old
#   scripts/golden/run-commands.sh build/softpinch out-new
#   /usr/bin/python3 scripts/golden/compare-outputs.py out-old out-new
#
# The studies run with 2 threads; their rows do not depend on it.
set -uo pipefail
if [ $# -ne 2 ]; then
  echo "usage: $0 SOFTPINCH_EXE OUT_DIR" >&2
  exit 2
fi
exe=$(realpath "$1")
out=$2
root=$(cd "$(dirname "$0")/../.." && pwd)
rm -rf "$out"
mkdir -p "$out"
out=$(realpath "$out")
cd "$root"
# Both binaries read this checkout's scenarios and studies (they name the files they read).
export SOFTPINCH_SCENARIO_DIR="$root/studies/scenarios" SOFTPINCH_STUDY_DIR="$root/studies"
# The reports are compared, so no --quiet (which prints nothing on success); no periodic
# progress lines either (a study's last one is masked: its rate and ETA are times).
export SOFTPINCH_PROGRESS_SECONDS=1e9

# run NAME ARGS...: softpinch ARGS, its files into $out/NAME (through --out where the
# command takes one), its stdout, stderr and exit code beside them.
run() {
  local name=$1
  shift
  mkdir -p "$out/$name"
  (cd "$out/$name" && "$exe" "$@" >stdout.txt 2>stderr.txt; echo $? >exit_code.txt)
  echo "$name: exit $(cat "$out/$name/exit_code.txt")"
}

for sc in paper centred; do
  run "simulate-$sc" simulate "$sc" --out files
  run "simulate-$sc-rk4" simulate "$sc" --set method=rk4 --t-end 2 --out files
  # A stiff run: auto hands it to RODAS4 (the exact Jacobian, the switch's record).
  run "simulate-$sc-stiff" simulate "$sc" --set c_phi=10 --t-end 2 --out files
  run "desired-compression-$sc" desired-compression "$sc"
  run "parameters-$sc" parameters "$sc"
  run "equilibrium-$sc-ipopt" equilibrium "$sc" --out files
  run "equilibrium-$sc-nlopt" equilibrium "$sc" --solver nlopt --out files
  run "stability-$sc" stability "$sc" --hopf c_phi --sweep c_phi=1e-5:1e-2:31:log --out files
done
run simulate-paper-undamped simulate paper --set c_phi=0 --t-end 10 --dt-out 0.01 --out files
run simulate-paper-view simulate paper --t-end 1 --view --out files
run simulate-paper-no-plot simulate paper --t-end 1 --no-plot --out files
for sc in contact_lost off_face past_rim tip_crushed; do
  run "simulate-$sc" simulate "$root/tests/scenarios/$sc.toml" --out files
done
run equilibrium-paper-from-simulation equilibrium paper --from-simulation 20 --out files
run equilibrium-paper-compare equilibrium paper --compare-simulation 10 --out files
run stability-paper-at stability paper --at "$out/equilibrium-paper-ipopt/files/equilibrium.json" --out files
run stability-paper-sweep-lin stability paper --sweep c2=0.01:0.1:5 --out files --no-plot
run view-paper view "$out/simulate-paper-no-plot/files" --out view.html
run continuation-k continuation paper --set c_phi=0 --param k=3e5:1.5e4 --ds-max 0.02 --out files
run continuation-k-family continuation paper --set c_phi=0 --param k=3e5:1.5e4 --ds-max 0.02 \
    --phase family-normal --out files
run continuation-k-previous continuation paper --set c_phi=0 --param k=3e5:1e5 --phase-at previous --out files
run continuation-M continuation paper --param M=0.5:1.5 --observable q11 --out files
run continuation-hopf-curve continuation paper --param k=3e5:5e4 --hopf-curve c_phi --out files
for st in spin_map stiffness_damping_map pose_basin; do
  run "study-$st" study "$st" --threads 2 --out files
  run "study-$st-dry-run" study "$st" --dry-run
done
run continuation-hopf-curve-over continuation paper --set c_phi=0 --param k=1e6:2e4 --hopf-curve c_phi \
    --over "$out/study-stiffness_damping_map/files" --out files
run study-spin_map-sample study spin_map --out "$out/study-spin_map/files" --sample 7
run simulate-paper-quiet simulate paper --t-end 0.5 --out files --quiet   # prints nothing
run study-spin_map-shard1 study spin_map --shard 1/2 --threads 2 --out files
run study-spin_map-shard2 study spin_map --shard 2/2 --threads 2 --out files
run study-spin_map-merge study merge "$out/study-spin_map-shard1/files" "$out/study-spin_map-shard2/files" \
    --out files
run study-spin_map-plot-only study spin_map --out "$out/study-spin_map-merge/files" --plot-only
# Refusals: one line each, exit 2, nothing written.
run refuse-set simulate paper --set k1=-1 --out files
run refuse-study study spin_map --set nonsense=1 --out files
run refuse-sweep stability paper --sweep k1=1:2:3 --out files
exit 0
