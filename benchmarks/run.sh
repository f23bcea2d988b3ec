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
# The commit measured, read now (the build's own record is from configure time).
commit=$(git -C "$here/.." rev-parse --short=12 HEAD 2>/dev/null || echo unknown)
if [ -n "$(git -C "$here/.." status --porcelain --untracked-files=no 2>/dev/null)" ]; then commit="$commit-dirty"; fi
for exe in "$build"/benchmarks/bench_*; do
  [ -x "$exe" ] || continue
  name=$(basename "$exe")
  "$exe" --benchmark_repetitions=9 --benchmark_report_aggregates_only=true \
         --benchmark_out="$here/results/${name}-${stamp}.json" --benchmark_out_format=json \
         --benchmark_context=softpinch_commit="$commit" "$@"
done
