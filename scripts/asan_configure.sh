#!/usr/bin/env bash
# Configures the instrumented clang build used by scripts/test.sh (CI) and scripts/fuzz.sh:
# ASan + UBSan (no recovery, leak check) and libFuzzer coverage, built cheaply enough for CI on two cores:
#  * only what the sanitizer job runs: the unit and integration tests (SNAPROM_TEST_LABELS), the
#    snaprom program (the CLI tests run it) and the fuzz harnesses; no benchmarks, no Python module
#    (an instrumented extension cannot load into the uninstrumented python3), no realdata/slow tests;
#  * -O1 -gline-tables-only: the optimisation level ASan is designed for, and line tables are all the
#    symbolised stack traces need (full -g makes the objects and the links several times larger);
#    asserts stay on (no NDEBUG), so Eigen's index checks and our debug asserts run too;
#  * lld links the ~80 test programs several times faster than ld.bfd.
# Usage: scripts/asan_configure.sh [BUILD_DIR]   (default build-asan; does nothing when configured)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
build=${1:-build-asan}
[ -f "$build/CMakeCache.txt" ] && exit 0
flags="-O1 -gline-tables-only"
linker=""
command -v ld.lld >/dev/null && linker="-fuse-ld=lld"
CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" -DCMAKE_C_FLAGS_RELWITHDEBINFO="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="$linker" -DCMAKE_SHARED_LINKER_FLAGS="$linker" \
  -DSNAPROM_WERROR=ON -DSNAPROM_SANITIZE=ON -DSNAPROM_FUZZ=ON \
  -DSNAPROM_BUILD_BENCH=OFF -DSNAPROM_BUILD_PYTHON=OFF -DSNAPROM_TEST_LABELS="unit;integration" >&2
