#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds, then runs ctest (unit, integration,
# realdata — which skip when ../shared/data is absent — and finally the `slow` label).
# Usage: scripts/test.sh [extra ctest args]      (SNAPROM_SKIP_SLOW=1 leaves out the slow label)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
build=${SNAPROM_BUILD_DIR:-build}
if [ "${CI:-}" = "true" ]; then
  export CMAKE_ARGS="${CMAKE_ARGS:-} -DSNAPROM_WERROR=ON"
fi
SNAPROM_TEST_DEPS=1 bash scripts/bootstrap.sh
start=$(date +%s)
ctest --test-dir "$build" --output-on-failure -j "${SNAPROM_JOBS:-$(nproc)}" -LE slow "$@"
if [ "${SNAPROM_SKIP_SLOW:-0}" != "1" ]; then
  ctest --test-dir "$build" --output-on-failure -L slow --no-tests=ignore "$@"
fi
echo "snaprom: test suite finished in $(( $(date +%s) - start )) s (after the build)"
