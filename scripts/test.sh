#!/usr/bin/env bash
# The quick start's test command, and what CI runs (.ci/run): installs what
# is missing, builds, and runs
#   1. the whole test suite (build/, Release);
#   2. the suite again under AddressSanitizer and UndefinedBehaviorSanitizer,
#      halting on the first report (build-asan/, clang, with the fuzz
#      targets), with the planted defects of tests/sanitizer that must stop;
#      tests labelled `long` (ctest LABELS, set in tests/CMakeLists.txt) are
#      left out there to stay within CI's time. None is labelled yet: label
#      only the slowest study tests, and only once a measured sanitizer pass
#      on CI's 2 cores is too slow (in the Release pass the slowest studies
#      are AnkleFeedbackLearning, 53 s, and Learning, 33 s);
#   3. each libFuzzer target for FUZZ_SECONDS (default 60) seconds
#      (scripts/fuzz.sh); a finding fails the run.
#
#   scripts/test.sh            all three
#   scripts/test.sh --quick    step 1 only
#
# Prints the wall-clock and CPU time of every step at the end.
set -euo pipefail
cd "$(dirname "$0")/.."
quick=0
case ${1:-} in
  "") ;;
  --quick) quick=1 ;;
  --sanitize) ;;  # the former opt-in: now always on
  *) echo "test.sh: error: unknown argument '$1' (expected --quick)" >&2; exit 2 ;;
esac
bash scripts/install_deps.sh
jobs=$(nproc)
timings=()
step() {  # step NAME COMMAND...: runs it, records its wall-clock and CPU seconds
  local name=$1
  shift
  local start=$SECONDS rc=0
  /usr/bin/time -f "%U %S" -o "$times" "$@" || rc=$?
  local cpu
  cpu=$(awk '{printf "%.0f", $1 + $2}' "$times")
  timings+=("$(printf '%-34s %6d s wall %7d s CPU' "$name" $((SECONDS - start)) "$cpu")")
  return $rc
}
times=$(mktemp)
trap 'rm -f "$times"; printf "test.sh: %s\n" "${timings[@]}"' EXIT

step "build" bash scripts/build.sh
step "test suite" ctest --test-dir build --output-on-failure -j "$jobs"
[ $quick -eq 1 ] && exit 0

# The sanitizers stop at the first report (-fno-sanitize-recover=all in the
# build, halt_on_error here); leaks of GiNaC's and CLN's caches are
# suppressed (tests/lsan.supp). The generator runs during the build, so
# these apply there too.
export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export LSAN_OPTIONS="suppressions=$(pwd)/tests/lsan.supp:print_suppressions=0"
clang=$(command -v clang++-14 || command -v clang++)
# -O1, as the sanitizers' documentation advises: a fraction of -O3's compile
# time on the large generated kernels, and the reports keep their lines.
# Without the Python module: an instrumented extension needs the interpreter
# to preload libasan; its C++ is what the other tests reach.
step "sanitizer build (clang)" env BUILD_DIR=build-asan bash scripts/build.sh -DCMAKE_CXX_COMPILER="$clang" \
  -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" \
  -DBIODYN_FUZZ=ON -DBIODYN_BUILD_BENCHMARKS=OFF -DBIODYN_BUILD_PYTHON=OFF
step "test suite, ASan+UBSan (not long)" ctest --test-dir build-asan --output-on-failure -j "$jobs" -LE long
step "fuzzing, ${FUZZ_SECONDS:-60} s per target" env BUILD_DIR=build-asan bash scripts/fuzz.sh --no-build
