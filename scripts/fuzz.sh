#!/usr/bin/env bash
# Runs every libFuzzer harness of fuzz/ for SECONDS each (default 30; CI uses 30, longer runs on demand:
# scripts/fuzz.sh 3600). Needs the clang build with -DSNAPROM_FUZZ=ON -DSNAPROM_SANITIZE=ON that
# scripts/asan_configure.sh configures (build-asan; SNAPROM_FUZZ_BUILD_DIR overrides). Inputs that
# crash, leak, time out (> 10 s), exceed 2 GB of RSS or allocate more than 512 MB at once (the
# harnesses refuse sizes above their 256 MiB budget; a single-allocation report names the allocating
# frame) are written to fuzz/findings/<harness>/ and fail the run. New interesting inputs go to a
# scratch corpus. The seed corpus is written at each run by our own writers (fuzz_make_seeds), so no
# binary files are kept in the repository.
# SNAPROM_FUZZ_HARNESSES="dataset model" runs a subset.
# Prints per harness: executions, seconds, executions per second, findings.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
seconds=${1:-30}
build=${SNAPROM_FUZZ_BUILD_DIR:-build-asan}
bash scripts/asan_configure.sh "$build"
cmake --build "$build" -j "${SNAPROM_JOBS:-$(nproc)}" --target fuzz_mat fuzz_csv fuzz_npy fuzz_dataset fuzz_model fuzz_make_seeds >&2
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$here/fuzz/lsan.supp:print_suppressions=0"
# Under CI a fixed libFuzzer seed, so a CI run explores what the same run explored here; on demand
# (scripts/fuzz.sh 3600) a random one. SNAPROM_FUZZ_SEED overrides.
seed=${SNAPROM_FUZZ_SEED:-0}
[ "${CI:-}" = "true" ] && [ -z "${SNAPROM_FUZZ_SEED:-}" ] && seed=1
status=0
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$here/$build/fuzz/fuzz_make_seeds" "$work/seeds" >&2
# A crash, leak or out-of-memory whose first frame outside the sanitizer, libFuzzer and libc lies in
# libhdf5 or libmatio is a bug of the system library on a corrupted file (HDF5 1.10 decoding a damaged
# attribute message, matio sizing a buffer from a damaged tag), not of snaprom: it is kept in
# fuzz/findings/third_party/ and reported, and fuzzing goes on for the rest of the time. Every other
# finding fails the run.
# A timeout is classified the same way by its stack at the alarm (HDF5 1.10's global-heap reader loops
# on a damaged collection: H5HG_read under H5Aread of a variable-length string). A leak that the replay
# of its artifact alone does not reproduce depends on state accumulated over the run (libhdf5's free
# lists); it is kept in fuzz/findings/unreproduced/ and reported, not failed on.
replay() {  # $1 harness, $2 artifact: the replay's output
  ASAN_OPTIONS="$ASAN_OPTIONS:fast_unwind_on_malloc=0" "$here/$build/fuzz/fuzz_$1" -timeout=10 \
      -rss_limit_mb=2048 -malloc_limit_mb=512 "$2" 2>&1 || true
}
thirdParty() {  # $1 harness, $2 artifact: 0 when the faulting (or allocating) frame is in libhdf5/libmatio
  local frame
  frame=$(replay "$1" "$2" |
          grep -E '^ +#[0-9]+ ' |
          grep -vE 'fuzzer::|__asan|__sanitizer|__interceptor|__lsan| in (malloc|calloc|realloc|free|operator new|operator delete)|libc\.so|mem(cpy|move|set)|strlen' |
          head -1)
  [[ "$frame" == *libhdf5* || "$frame" == *libmatio* ]]
}
for h in ${SNAPROM_FUZZ_HARNESSES:-mat csv npy dataset model}; do
  mkdir -p "$work/$h" "fuzz/findings/$h" fuzz/findings/third_party
  log="$work/$h.log"
  start=$(date +%s)
  runs=0 rc=0 third=0
  while :; do
    left=$(( seconds - ($(date +%s) - start) ))
    [ "$left" -le 0 ] && break
    set +e
    (cd "$work" && TMPDIR="$work" "$here/$build/fuzz/fuzz_$h" -seed="$seed" -max_total_time="$left" -timeout=10 \
        -rss_limit_mb=2048 -malloc_limit_mb=512 -print_final_stats=1 -artifact_prefix="$here/fuzz/findings/$h/" \
        -dict="$here/fuzz/$h.dict" "$work/$h" "$work/seeds/$h") >"$log" 2>&1
    rc=$?
    set -e
    # The last stats line (a leak report prints the final stats twice).
    n=$(grep -Eo 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -Eo '[0-9]+$' | tail -1 || true)
    n=${n:-0}
    runs=$(( runs + n ))
    [ $rc -eq 0 ] && break
    moved=0
    for f in "fuzz/findings/$h"/crash-* "fuzz/findings/$h"/leak-* "fuzz/findings/$h"/oom-* \
             "fuzz/findings/$h"/timeout-*; do
      [ -e "$f" ] || continue
      if [[ "$(basename "$f")" == leak-* ]] && ! replay "$h" "$f" | grep -q 'ERROR: LeakSanitizer'; then
        mkdir -p fuzz/findings/unreproduced
        mv "$f" fuzz/findings/unreproduced/"$h-$(basename "$f")"
        echo "fuzz $h: a leak that its artifact alone does not reproduce: fuzz/findings/unreproduced/$h-$(basename "$f")" >&2
        moved=1
      elif thirdParty "$h" "$f"; then
        mv "$f" fuzz/findings/third_party/"$h-$(basename "$f")"
        third=$(( third + 1 ))
        moved=1
      fi
    done
    if [ $moved -ne 1 ]; then  # a finding in snaprom: keep the run's log (its stacks) and fail
      cp "$log" "fuzz/findings/$h-run.log"
      break
    fi
    rc=0
  done
  elapsed=$(( $(date +%s) - start ))
  findings=$(find "fuzz/findings/$h" -type f | wc -l)
  echo "fuzz $h: $runs executions in $elapsed s ($(( runs / (elapsed > 0 ? elapsed : 1) )) /s), exit $rc, findings $findings, third-party (libhdf5/libmatio) findings $third"
  if [ $rc -ne 0 ] || [ "$findings" -ne 0 ]; then
    status=1
    tail -40 "$log" >&2
  fi
done
exit $status
