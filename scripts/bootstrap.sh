#!/usr/bin/env bash
# Installs the Debian packages snaprom needs (when missing) and builds it into build/.
# Usage: scripts/bootstrap.sh [--no-build]
# Environment: SNAPROM_BUILD_DIR (default build), SNAPROM_JOBS (default nproc), CMAKE_ARGS.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"

packages=(cmake g++ make pkg-config ccache
          libeigen3-dev libspectra-dev libhdf5-dev hdf5-tools libceres-dev
          libgtest-dev libgmock-dev libbenchmark-dev libmatio-dev libcli11-dev nlohmann-json3-dev
          libopenblas-dev liblapacke-dev
          python3-h5py python3-numpy python3-scipy python3-sklearn
          chromium fonts-dejavu-core)
# Only the test suite needs these (scripts/test.sh sets SNAPROM_TEST_DEPS=1): the Python module's
# build and tests, Octave for the MATLAB export, an SDP solver for LPV stability certificates,
# clang's libFuzzer for the fuzz harnesses.
if [ "${SNAPROM_TEST_DEPS:-0}" = "1" ]; then
  packages+=(python3-dev pybind11-dev python3-pybind11 python3-pytest python3-matplotlib
             octave octave-control coinor-csdp libdsdp-dev clang libfuzzer-14-dev)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "snaprom: installing ${missing[*]}" >&2
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

[ "${1:-}" = "--no-build" ] && exit 0
build=${SNAPROM_BUILD_DIR:-build}
jobs=${SNAPROM_JOBS:-$(nproc)}
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-} >&2
fi
cmake --build "$build" -j "$jobs" >&2
