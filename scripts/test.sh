#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds, then runs ctest (unit, integration,
# realdata — which skip when ../shared/data is absent — and finally the `slow` label).
# Usage: scripts/test.sh [extra ctest args]      (SNAPROM_SKIP_SLOW=1 leaves out the slow label)
#
# Under CI=true (.ci/run) also (issue 20), in this order, all of it within SNAPROM_CI_MINUTES (85 of
# CI's 90; issue 20's 60-minute target is not met yet: about 68 min estimated on an idle machine):
#  1. warnings are errors; the gcc Release build in build/ (everything: library, CLI, all tests,
#     benchmarks, Python module); ctest without the slow and realdata labels;
#  2. the realdata label, which must run: a missing ../shared/data (or $SNAPROM_DATA_DIR) fails the
#     job, and so does any realdata test that would skip (SNAPROM_DATA_REQUIRED=1);
#  3. the slow label (SNAPROM_SKIP_SLOW=1 leaves it out);
#  4. gating: an ASan + UBSan clang build in build-asan (scripts/asan_configure.sh: -O1, line tables,
#     no recovery, leak check; only the library, the CLI, the unit and integration tests and the fuzz
#     harnesses) runs the unit and integration labels except tests/install and the 64 MiB
#     --memory-limit fits (ASan's own memory is above it) — any failed test or
#     sanitizer report, including a leak, fails CI;
#  5. gating (SNAPROM_FUZZ_GATING=0 makes it advisory): the libFuzzer harnesses run for
#     SNAPROM_FUZZ_SECONDS (default 30) each on seeds written by fuzz_make_seeds (scripts/fuzz.sh);
#     a crash, a leak, a timeout or an out-of-memory is a finding (except one whose faulting frame
#     lies in libhdf5/libmatio: kept in fuzz/findings/third_party/; a leak its artifact alone does not
#     reproduce: fuzz/findings/unreproduced/).
#  Steps 4 and 5 get what is left of the budget; running out of it is a loud WARNING naming the step
#  that was not completed (so that CI's own limit is never hit), any failure within it fails CI.
# SNAPROM_SKIP_SANITIZE=1 / SNAPROM_SKIP_FUZZ=1 leave steps 4 / 5 out.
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
if [ "$ci" = true ]; then
  ctest --test-dir "$build" --output-on-failure -j "${SNAPROM_JOBS:-$(nproc)}" -LE "slow|realdata" "$@"
  # Every realdata test must have run (none skipped): ctest lists skipped tests as "Not Run"/"Skipped".
  realdata_log=$(mktemp)
  ctest --test-dir "$build" --output-on-failure -L realdata -j "${SNAPROM_JOBS:-$(nproc)}" --no-tests=error \
      "$@" | tee "$realdata_log"
  if grep -Eq "Skipped|Not Run" "$realdata_log"; then
    echo "snaprom: realdata tests were skipped under CI=true" >&2
    exit 1
  fi
  rm -f "$realdata_log"
else
  ctest --test-dir "$build" --output-on-failure -j "${SNAPROM_JOBS:-$(nproc)}" -LE slow "$@"
fi
if [ "${SNAPROM_SKIP_SLOW:-0}" != "1" ]; then
  ctest --test-dir "$build" --output-on-failure -L slow --no-tests=ignore "$@"
fi
echo "snaprom: test suite finished in $(( $(date +%s) - start )) s (after the build)"

if [ "$ci" = true ] && [ "${SNAPROM_SKIP_SANITIZE:-0}" != "1" ]; then
  # The sanitizer + fuzz job (gating): any sanitizer report, leak or failed test fails CI; running out
  # of the time budget is a warning (the step is reported as not checked).
  asan_start=$(date +%s)
  asan=${SNAPROM_ASAN_BUILD_DIR:-build-asan}
  bash scripts/asan_configure.sh "$asan"
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:handle_abort=1:strict_string_checks=1:detect_stack_use_after_return=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  export LSAN_OPTIONS="suppressions=$here/fuzz/lsan.supp:print_suppressions=0"
  # Two ctest jobs on two cores: OpenMP threads that spin while waiting would starve each other.
  export OMP_WAIT_POLICY=PASSIVE
  # The whole script must end within SNAPROM_CI_MINUTES (default 85): every step of this job gets what
  # is left, keeping the fuzz time (5 harnesses) plus a margin in reserve.
  fuzz_seconds=${SNAPROM_FUZZ_SECONDS:-30}
  [ "${SNAPROM_SKIP_FUZZ:-0}" = "1" ] && fuzz_seconds=0
  reserve=$(( 5 * fuzz_seconds + 120 ))
  left() { echo $(( ${SNAPROM_CI_MINUTES:-85} * 60 - ($(date +%s) - script_start) - $1 )); }
  fail() { echo "snaprom: the sanitizer/fuzz job FAILED: $*" >&2; exit 1; }
  # timed BUDGET WHAT CMD...: CMD within BUDGET seconds. Out of time: a warning, status 1 (the later
  # steps are skipped); any other failure fails CI.
  timed() {
    local b=$1 what=$2 rc=0
    shift 2
    if [ "$b" -le 0 ]; then
      echo "snaprom: WARNING: no time left for $what: NOT CHECKED" >&2
      return 1
    fi
    timeout "$b" "$@" || rc=$?
    if [ "$rc" -eq 124 ]; then
      echo "snaprom: WARNING: $what ran out of its $b s budget: NOT CHECKED" >&2
      return 1
    fi
    [ "$rc" -eq 0 ] || fail "$what"
  }
  if timed "$(left "$reserve")" "the ASan + UBSan build" cmake --build "$asan" -j "${SNAPROM_JOBS:-$(nproc)}" >&2
  then
    echo "snaprom: ASan + UBSan build finished in $(( $(date +%s) - asan_start )) s"
    suite_start=$(date +%s)
    # Left out: the runs that fit under a 64 MiB --memory-limit (ASan's shadow memory and runtime put
    # the baseline RSS above 64 MiB, so the CLI rightly refuses); the gcc build runs them.
    if timed "$(left "$reserve")" "the ASan + UBSan unit/integration suite" \
        ctest --test-dir "$asan" --output-on-failure -j "${SNAPROM_JOBS:-$(nproc)}" \
        -L "unit|integration" -E '^tools\.FitOutOfCore\.[A-Za-z]+UnderMemoryLimit$' --no-tests=error "$@"
    then
      echo "snaprom: ASan + UBSan suite finished in $(( $(date +%s) - suite_start )) s"
    else
      fuzz_seconds=0
    fi
  else
    fuzz_seconds=0
  fi
  if [ "$fuzz_seconds" -gt 0 ]; then
    # Gating: a finding in snaprom's code fails CI (fuzz.sh classifies the libhdf5/libmatio ones,
    # docs/hostile_inputs.md); running out of the budget is the loud NOT CHECKED warning of step 4.
    budget=$(left 0)
    set +e
    timeout "$budget" env SNAPROM_FUZZ_BUILD_DIR="$asan" bash scripts/fuzz.sh "$fuzz_seconds"
    rc=$?
    set -e
    if [ $rc -eq 124 ]; then
      echo "snaprom: WARNING: fuzzing NOT CHECKED to the end: the CI time budget ran out" >&2
    elif [ $rc -ne 0 ]; then
      [ "${SNAPROM_FUZZ_GATING:-1}" = "1" ] && fail "fuzzing (a finding, see fuzz/findings/)"
      echo "snaprom: WARNING: the fuzz job FAILED (see fuzz/findings/); advisory (SNAPROM_FUZZ_GATING=0)" >&2
    fi
  fi
  echo "snaprom: sanitizer + fuzz job finished in $(( $(date +%s) - asan_start )) s"
fi
echo "snaprom: CI script finished in $(( $(date +%s) - script_start )) s"
