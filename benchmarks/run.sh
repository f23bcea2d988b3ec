#!/usr/bin/env bash
# Runs the benchmark suite and keeps the Google Benchmark JSON (with the commit and CPU)
# under benchmarks/results/. Usage: benchmarks/run.sh [BUILD_DIR] [extra benchmark flags]
# Compare two results on the same machine only, e.g. with Google Benchmark's compare.py.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-"$here/../build"}
shift || true
mkdir -p "$here/results"
stamp=$(date -u +%Y%m%dT%H%M%SZ)
for exe in "$build"/benchmarks/bench_*; do
  [ -x "$exe" ] || continue
  name=$(basename "$exe")
  "$exe" --benchmark_repetitions=9 --benchmark_report_aggregates_only=true \
         --benchmark_out="$here/results/${name}-${stamp}.json" --benchmark_out_format=json "$@"
done
