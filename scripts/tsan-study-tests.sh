#!/usr/bin/env bash
# ThreadSanitizer build of the parallel study code, and its tests: the study runner with 1
# and 2 threads, resuming, and Ipopt called from several threads at once. GCC's libgomp is
# not instrumented for TSan, so this build runs the studies' loop on std::thread
# (SOFTPINCH_TSAN_LOOP, parallel_for.hpp); the loop body is the same code.
# Usage: scripts/tsan-study-tests.sh [BUILD_DIR]   (default build-tsan)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-tsan}
# Only what its three tests need: no benchmarks, no viewer page (no npm; test_study_maps draws
# no view), no MPI, no Python module, and line tables only (-g1) for the reports.
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
  -DSOFTPINCH_BUILD_BENCHMARKS=OFF -DSOFTPINCH_BUILD_VIEWER=OFF -DSOFTPINCH_WITH_MPI=OFF \
  -DSOFTPINCH_WITH_PYTHON=OFF \
  -DSOFTPINCH_TSAN_LOOP=ON -DCMAKE_CXX_FLAGS="-fsanitize=thread -fno-omit-frame-pointer"
cmake --build "$build" -j2 --target test_study_run test_study_maps test_ipopt_threads
export TSAN_OPTIONS="halt_on_error=1 exitcode=66 second_deadlock_stack=1"
"$build/tests/studies/test_study_run" --gtest_filter='StudyRun.*'
"$build/tests/app/test_study_maps"
"$build/tests/analysis/test_ipopt_threads"
