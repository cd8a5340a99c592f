#!/usr/bin/env bash
# Installs the Debian packages snaprom needs (when missing) and builds it into build/, telling the
# user what it does: which packages it installs, then a one-line build progress (k/n steps).
# Usage: scripts/bootstrap.sh [--no-build] [--target T ...]   (default: every target)
# Environment: SNAPROM_BUILD_DIR (default build), SNAPROM_JOBS (default nproc), CMAKE_ARGS,
#              SNAPROM_TEST_DEPS=1 (also the test-only packages), SNAPROM_VERBOSE=1 (full build log).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"

say() { printf 'snaprom: %s\n' "$*" >&2; }

packages=(cmake g++ make pkg-config ccache
          libeigen3-dev libspectra-dev libhdf5-dev hdf5-tools libceres-dev
          libgtest-dev libgmock-dev libbenchmark-dev libmatio-dev libcli11-dev nlohmann-json3-dev
          libopenblas-dev liblapacke-dev openmpi-bin libopenmpi-dev
          python3-h5py python3-numpy python3-scipy python3-sklearn)
# Only the test suite needs these (scripts/test.sh sets SNAPROM_TEST_DEPS=1): the Python module's
# build and tests, Octave for the MATLAB export, an SDP solver for LPV stability certificates,
# clang's libFuzzer for the fuzz harnesses, libomp for clang's OpenMP, lld to link the instrumented build,
# headless Chromium (+ a font) for the report screenshot tests (they skip with a message without it).
if [ "${SNAPROM_TEST_DEPS:-0}" = "1" ]; then
  packages+=(chromium fonts-dejavu-core
             python3-dev pybind11-dev python3-pybind11 python3-pytest python3-matplotlib
             octave octave-control coinor-csdp libdsdp-dev clang libfuzzer-14-dev libomp-dev lld)
fi

no_build=0
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --no-build) no_build=1 ;;
    --target) shift; targets+=("$1") ;;
    *) say "bootstrap: unknown argument '$1'"; exit 2 ;;
  esac
  shift
done

# One dpkg-query for all packages (one call per package costs seconds).
installed=$(dpkg-query -W -f='${Package} ${Status}\n' "${packages[@]}" 2>/dev/null |
            awk '$NF == "installed" {print $1}' || true)
missing=()
for p in "${packages[@]}"; do
  grep -qx "$p" <<<"$installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  say "installing ${#missing[@]} Debian packages: ${missing[*]}"
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo=sudo
  say "apt-get update ..."
  $sudo apt-get update -qq >&2
  # apt prints one line per package it unpacks and sets up: count them as progress.
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends "${missing[@]}" 2>&1 |
    awk '/^Get:/ {g++} /^Setting up/ {s++; printf "\rsnaprom: apt: %d downloaded, %d set up", g, s > "/dev/stderr"}
         /^E:/ {print > "/dev/stderr"} END {if (s) print "" > "/dev/stderr"}'
  [ "${PIPESTATUS[0]}" -eq 0 ] || { say "apt-get install failed"; exit 1; }
fi

[ "$no_build" = 1 ] && exit 0
build=${SNAPROM_BUILD_DIR:-build}
jobs=${SNAPROM_JOBS:-$(nproc)}
if [ ! -f "$build/CMakeCache.txt" ]; then
  say "configuring the build in $build/ ..."
  log=$(mktemp)
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-} >"$log" 2>&1 ||
    { cat "$log" >&2; rm -f "$log"; exit 1; }
  rm -f "$log"
fi
target_args=()
for t in "${targets[@]}"; do target_args+=(--target "$t"); done
what=${targets[*]:-everything}
if [ "${SNAPROM_VERBOSE:-0}" = "1" ]; then
  cmake --build "$build" -j "$jobs" "${target_args[@]}" >&2
  exit 0
fi
# Make prints "[ 42%] Building ..." lines: on a terminal one updating line, in a log a line per
# tenth of the build; errors in full.
tty=0
[ -t 2 ] && tty=1
log=$(mktemp)
set +e
cmake --build "$build" -j "$jobs" "${target_args[@]}" 2>&1 | tee "$log" |
  awk -v what="$what" -v tty="$tty" '
    /^\[ *[0-9]+%\]/ {p = $0; sub(/\].*/, "", p); sub(/\[ */, "", p); p += 0
      # Only steps that compile or link count ("Built target" lines of an up-to-date tree do not).
      if ($0 !~ /Building|Linking/) next
      work = 1
      if (tty) {printf "\rsnaprom: building %s: %d%%", what, p > "/dev/stderr"; fflush("/dev/stderr")}
      else if (p >= last + 10) {printf "snaprom: building %s: %d%%\n", what, p > "/dev/stderr"; last = p}}
    END {if (tty && work) print "" > "/dev/stderr"
         if (!work) printf "snaprom: %s is up to date\n", what > "/dev/stderr"}'
rc=${PIPESTATUS[0]}
set -e
if [ "$rc" -ne 0 ]; then
  grep -E "error|Error|warning" "$log" | head -40 >&2
  say "build failed (full log: $log)"
  exit "$rc"
fi
rm -f "$log"
