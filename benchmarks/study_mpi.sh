#!/usr/bin/env bash
# Throughput of `softpinch study` on one machine: OpenMP threads against MPI ranks, and the
# cost of MPI rank 0's bookkeeping per sample (reports/studies.md, "Across machines").
#
#   benchmarks/study_mpi.sh [BUILD_DIR] [REPEATS] [STUDY [--set NAME=VALUE ...]]
#
# Each repeat runs, one after another (so that other load on the machine hits every variant
# alike): 1 and 2 OpenMP threads; 1 and 2 MPI ranks x 1 thread; 2 ranks with rank 0 only
# handing out work (--master-threads 0). Prints every run and the medians of samples/s
# (study.json: samples evaluated / wall time of the run, MPI start-up not included), of the
# command's whole time, and of rank 0's time per sample. Then a stress run of very short
# samples (t_end = 10 ms), where rank 0's bookkeeping is the largest share.
set -euo pipefail
build=${1:-build}
repeats=${2:-5}
study=${3:-spin_map}
shift $(($# < 3 ? $# : 3))
extra=("$@")  # e.g. --set t_end=40: longer samples, start-up costs a smaller share
exe="$build/softpinch"
mpirun=(mpirun --oversubscribe -n)
[ "$(id -u)" = 0 ] && mpirun=(mpirun --allow-run-as-root --oversubscribe -n)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

field() { sed -n "s/^ *\"$2\": \([0-9.e+-]*\),\{0,1\}$/\1/p" "$1" | head -1; }
calc() { awk "BEGIN { printf \"%.6g\", $1 }"; }
median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }

run() {  # NAME COMMAND...: one run into $work/NAME; appends "samples/s wall_s cpu_s master_s_per_sample"
  local name=$1
  shift
  local times
  times=$({ TIMEFORMAT='%R %U %S'; time "$@" ${extra[@]+"${extra[@]}"} --quiet --no-plot --fresh --out "$work/$name" \
    >/dev/null; } 2>&1 | tail -1)
  local rate per wall cpu
  rate=$(field "$work/$name/study.json" samples_per_second)
  per=$(field "$work/$name/study.json" master_seconds_per_sample)
  wall=$(echo "$times" | cut -d' ' -f1)
  cpu=$(calc "$(echo "$times" | cut -d' ' -f2) + $(echo "$times" | cut -d' ' -f3)")
  echo "$rate $wall $cpu ${per:-0}" >>"$work/$name.txt"
  printf '  %-12s %8.2f samples/s  %6.2f s wall  %6.2f s cpu%s\n' "$name" "$rate" "$wall" "$cpu" \
    "${per:+  rank 0: $(calc "$per * 1e6") us/sample}"
}

samples=$("$exe" study "$study" ${extra[@]+"${extra[@]}"} --dry-run | sed -n 's/^  samples *\([0-9]*\).*/\1/p')
echo "softpinch study $study ${extra[*]:-}: $samples samples," \
  "$(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq 1 "$repeats"); do
  echo "repeat $r"
  run omp_1 "$exe" study "$study" --threads 1
  run omp_2 "$exe" study "$study" --threads 2
  run mpi_1x1 "${mpirun[@]}" 1 "$exe" study "$study" --threads 1
  run mpi_2x1 "${mpirun[@]}" 2 "$exe" study "$study" --threads 1
  run mpi_2x1_m0 "${mpirun[@]}" 2 "$exe" study "$study" --threads 1 --master-threads 0
done
echo "medians of $repeats (load now $(cut -d' ' -f1-3 /proc/loadavg)); cpu: user + sys of every process of the run"
for name in omp_1 omp_2 mpi_1x1 mpi_2x1 mpi_2x1_m0; do
  rate=$(cut -d' ' -f1 "$work/$name.txt" | median)
  wall=$(cut -d' ' -f2 "$work/$name.txt" | median)
  cpu=$(cut -d' ' -f3 "$work/$name.txt" | median)
  per=$(cut -d' ' -f4 "$work/$name.txt" | median)
  printf '  %-12s %8.2f samples/s  %6.2f s wall  %6.2f s cpu  %6.2f ms cpu/sample  rank 0 %6.1f us/sample\n' "$name" \
    "$rate" "$wall" "$cpu" "$(calc "1000 * $cpu / $samples")" "$(calc "$per * 1e6")"
done
omp2=$(cut -d' ' -f1 "$work/omp_2.txt" | median)
mpi2=$(cut -d' ' -f1 "$work/mpi_2x1.txt" | median)
omp2c=$(cut -d' ' -f3 "$work/omp_2.txt" | median)
mpi2c=$(cut -d' ' -f3 "$work/mpi_2x1.txt" | median)
echo "  2 ranks x 1 thread against 2 OpenMP threads: $(calc "100 * $mpi2 / $omp2") % of the samples/s," \
  "$(calc "100 * $omp2c / $mpi2c") % of the samples per cpu second"

# Stress: 4000 samples of 1 ms runs.
cat >"$work/short.toml" <<'EOF'
# very short samples: rank 0's bookkeeping per sample
scenario = "paper"
[set]
t_end = 0.01
[[axis]]
name = "spin_rate0"
from = 0.0
to = 20.0
n = 40
[random]
method = "monte-carlo"
samples = 100
seed = 1
[[random.input]]
name = "mean_Z0"
low = -6e-3
high = -4e-3
EOF
echo "stress: 4000 samples of t_end = 10 ms, 2 ranks x 1 thread"
rm -f "$work/stress.txt"
for r in $(seq 1 "$repeats"); do extra=(); run stress "${mpirun[@]}" 2 "$exe" study "$work/short.toml" --threads 1; done
j="$work/stress/study.json"
per=$(cut -d' ' -f4 "$work/stress.txt" | median)
echo "  median $(cut -d' ' -f1 "$work/stress.txt" | median) samples/s, rank 0 $(calc "$per * 1e6") us/sample;" \
  "last run: $(field "$j" messages_received)" \
  "messages, $(field "$j" bytes_received) bytes received, $(field "$j" bytes_sent) bytes sent, $(field "$j" blocks) blocks," \
  "rank 0's MPI thread $(calc "$(field "$j" master_cpu_seconds_per_sample) * 1e6") us cpu/sample in all"
