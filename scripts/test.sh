#!/usr/bin/env bash
# The quick start's second command: installs what is missing, builds, and runs
# the whole test suite. `scripts/test.sh --sanitize` runs it once more under
# AddressSanitizer and UndefinedBehaviorSanitizer (build-asan/).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
(cd build && ctest --output-on-failure -j "$(nproc)")
if [ "${1:-}" = "--sanitize" ]; then
  # The generator runs during the build, so the suppressions apply there too.
  export ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS="suppressions=$(pwd)/tests/lsan.supp:print_suppressions=0"
  BUILD_DIR=build-asan bash scripts/build.sh -DBIODYN_SANITIZE=ON -DBIODYN_BUILD_BENCHMARKS=OFF
  (cd build-asan && ctest --output-on-failure -j "$(nproc)")
fi
