#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds, then runs ctest (unit, integration,
# realdata — which skip when ../shared/data is absent — and finally the `slow` label).
# Usage: scripts/test.sh [extra ctest args]      (SNAPROM_SKIP_SLOW=1 leaves out the slow label)
#
# Under CI=true also (issue 20):
#  * warnings are errors, and the realdata tests must run: a missing ../shared/data (or
#    $SNAPROM_DATA_DIR) fails the job, and so does any realdata test that would skip
#    (SNAPROM_DATA_REQUIRED=1);
#  * (advisory until validated, SNAPROM_SANITIZE_GATING=1 makes it fatal) an ASan + UBSan build with
#    clang in build-asan (SNAPROM_SANITIZE=ON, SNAPROM_FUZZ=ON) runs the unit
#    and integration labels (any sanitizer report, including a leak, fails);
#  * the libFuzzer harnesses run for SNAPROM_FUZZ_SECONDS (default 30) each on seeds written by fuzz_make_seeds
#    (scripts/fuzz.sh): a crash, a leak, a timeout or an out-of-memory fails.
# SNAPROM_SKIP_SANITIZE=1 / SNAPROM_SKIP_FUZZ=1 leave those jobs out.
set -euo pipefail
script_start=$(date +%s)
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
build=${SNAPROM_BUILD_DIR:-build}
ci=false
if [ "${CI:-}" = "true" ]; then
  ci=true
  export CMAKE_ARGS="${CMAKE_ARGS:-} -DSNAPROM_WERROR=ON"
  data=${SNAPROM_DATA_DIR:-$here/../shared/data}
  if [ ! -d "$data" ]; then
    echo "snaprom: CI=true but the reference data folder '$data' is missing: the realdata tests must run" >&2
    exit 1
  fi
  export SNAPROM_DATA_REQUIRED=1
fi
SNAPROM_TEST_DEPS=1 bash scripts/bootstrap.sh
start=$(date +%s)
ctest --test-dir "$build" --output-on-failure -j "${SNAPROM_JOBS:-$(nproc)}" -LE slow "$@"
if [ "$ci" = true ]; then
  # Every realdata test must have run (none skipped): ctest lists skipped tests as "Not Run"/"Skipped".
  realdata_log=$(mktemp)
  ctest --test-dir "$build" -L realdata -j "${SNAPROM_JOBS:-$(nproc)}" --no-tests=error "$@" | tee "$realdata_log"
  if grep -Eq "Skipped|Not Run" "$realdata_log"; then
    echo "snaprom: realdata tests were skipped under CI=true" >&2
    exit 1
  fi
  rm -f "$realdata_log"
fi
if [ "${SNAPROM_SKIP_SLOW:-0}" != "1" ]; then
  ctest --test-dir "$build" --output-on-failure -L slow --no-tests=ignore "$@"
fi
echo "snaprom: test suite finished in $(( $(date +%s) - start )) s (after the build)"

if [ "$ci" = true ] && [ "${SNAPROM_SKIP_SANITIZE:-0}" != "1" ]; then
  # The sanitizer + fuzz job is advisory until its first complete run has been checked: a failure is
  # printed loudly and reported, but does not fail CI. SNAPROM_SANITIZE_GATING=1 makes it fatal.
  sanitize_status=0
  asan_start=$(date +%s)
  asan=${SNAPROM_ASAN_BUILD_DIR:-build-asan}
  if [ ! -f "$asan/CMakeCache.txt" ]; then
    # No Python module here: an ASan-instrumented extension cannot load into the uninstrumented python3.
    CC=clang CXX=clang++ cmake -S . -B "$asan" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSNAPROM_WERROR=ON \
      -DSNAPROM_SANITIZE=ON -DSNAPROM_FUZZ=ON -DSNAPROM_BUILD_BENCH=OFF -DSNAPROM_BUILD_PYTHON=OFF >&2
  fi
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  export LSAN_OPTIONS="suppressions=$here/fuzz/lsan.supp:print_suppressions=0"
  # CI has 90 minutes for the whole script: the advisory job gets what is left of 80 (a cold clang
  # build takes about half an hour on the 2-core machine), then stops with a message.
  budget=$(( ${SNAPROM_CI_MINUTES:-80} * 60 - ($(date +%s) - script_start) ))
  if [ "$budget" -lt 600 ]; then
    echo "snaprom: WARNING: no time left for the sanitizer job ($budget s)" >&2
    sanitize_status=1
  elif timeout "$budget" cmake --build "$asan" -j "${SNAPROM_JOBS:-$(nproc)}" >&2; then
    budget=$(( ${SNAPROM_CI_MINUTES:-80} * 60 - ($(date +%s) - script_start) ))
    if [ "$budget" -lt 60 ] ||
       ! timeout "$budget" ctest --test-dir "$asan" --output-on-failure -j "${SNAPROM_JOBS:-$(nproc)}" \
           -L "unit|integration" "$@"; then
      sanitize_status=1
    fi
  else
    sanitize_status=1
  fi
  echo "snaprom: ASan + UBSan build and suite finished in $(( $(date +%s) - asan_start )) s (status $sanitize_status)"
  budget=$(( ${SNAPROM_CI_MINUTES:-80} * 60 - ($(date +%s) - script_start) ))
  if [ "${SNAPROM_SKIP_FUZZ:-0}" != "1" ] && [ "$budget" -gt 300 ]; then
    timeout "$budget" env SNAPROM_FUZZ_BUILD_DIR="$asan" bash scripts/fuzz.sh "${SNAPROM_FUZZ_SECONDS:-30}" ||
      sanitize_status=1
  elif [ "${SNAPROM_SKIP_FUZZ:-0}" != "1" ]; then
    echo "snaprom: WARNING: no time left for the fuzz job ($budget s)" >&2
    sanitize_status=1
  fi
  if [ "$sanitize_status" -ne 0 ]; then
    echo "snaprom: WARNING: the sanitizer/fuzz job FAILED (see above); advisory until validated" >&2
    if [ "${SNAPROM_SANITIZE_GATING:-0}" = "1" ]; then exit 1; fi
  fi
fi
exit 0
