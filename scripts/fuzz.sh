#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, AddressSanitizer + UBSan, coverage) in
# BUILD_DIR (default build-asan, shared with the sanitizer test suite) and
# runs each for a bounded time on a copy of its seed corpus.
#
#   scripts/fuzz.sh [--seconds N] [--jobs J] [--no-build] [TARGET...]
#
# TARGET: model, problem, schedule, sweep (default: all). --seconds: per
# target (default FUZZ_SECONDS or 60). --jobs: targets run at once (default
# the number of cores). A finding (crash, sanitizer report, hang of more
# than 30 s, a broken message contract, more than 2 GB of memory) fails
# the script; its input is copied to tests/fuzz/regressions/TARGET/, where
# the test fuzz_replay_TARGET of the normal suite replays it: fix the
# cause, then commit the input. The last run's figures (executions,
# coverage, features) are in BUILD_DIR/fuzz/TARGET.log; the corpus grown
# during a run stays in BUILD_DIR/fuzz/corpus/TARGET (not committed).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
build_dir=${BUILD_DIR:-build-asan}
seconds=${FUZZ_SECONDS:-60}
jobs=$(nproc)
build=1
targets=()
while [ $# -gt 0 ]; do
  case $1 in
    --seconds) seconds=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --no-build) build=0; shift ;;
    model|problem|schedule|sweep) targets+=("$1"); shift ;;
    *) echo "fuzz.sh: error: unknown argument '$1' (expected --seconds N, --jobs J, --no-build, model, problem, schedule, sweep)" >&2; exit 2 ;;
  esac
done
[ ${#targets[@]} -gt 0 ] || targets=(model problem schedule sweep)
[[ $seconds =~ ^[1-9][0-9]*$ ]] || { echo "fuzz.sh: error: --seconds must be a positive whole number, got '$seconds'" >&2; exit 2; }
[[ $jobs =~ ^[1-9][0-9]*$ ]] || { echo "fuzz.sh: error: --jobs must be a positive whole number, got '$jobs'" >&2; exit 2; }

clang=$(command -v clang++-14 || command -v clang++ || true)
[ -n "$clang" ] || { echo "fuzz.sh: error: no clang++ (scripts/install_deps.sh installs clang-14)" >&2; exit 1; }
if [ $build -eq 1 ]; then
  # The flags of scripts/test.sh's sanitizer build, so both share one build folder.
  BUILD_DIR=$build_dir bash scripts/build.sh -DCMAKE_CXX_COMPILER="$clang" -DBIODYN_FUZZ=ON \
    -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" -DBIODYN_BUILD_BENCHMARKS=OFF
fi

# The sanitizers stop at the first report; leaks of GiNaC's and CLN's
# caches are suppressed (tests/lsan.supp).
export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$root/tests/lsan.supp:print_suppressions=0}

work=$build_dir/fuzz
mkdir -p "$work"
run_one() {  # run_one TARGET: fuzz it for $seconds; exit status 0 when nothing was found
  local t=$1
  local corpus=$work/corpus/$t artifacts=$work/artifacts/$t/
  rm -rf "$artifacts"
  mkdir -p "$corpus" "$artifacts"
  cp -n tests/fuzz/corpus/$t/* "$corpus"/ 2>/dev/null || true
  local dict=()
  [ -f tests/fuzz/$t.dict ] && dict=(-dict=tests/fuzz/$t.dict)
  local rc=0
  "$build_dir/tests/fuzz/fuzz_$t" "$corpus" "${dict[@]}" -max_total_time="$seconds" -timeout=30 \
    -rss_limit_mb=2048 -max_len=16384 -print_final_stats=1 -artifact_prefix="$artifacts" \
    >"$work/$t.log" 2>&1 || rc=$?
  if [ $rc -ne 0 ] || [ -n "$(ls -A "$artifacts")" ]; then
    mkdir -p tests/fuzz/regressions/$t
    cp "$artifacts"/* tests/fuzz/regressions/$t/ 2>/dev/null || true
    echo "fuzz.sh: $t: FINDING (exit $rc), input copied to tests/fuzz/regressions/$t/; log: $work/$t.log"
    grep -m3 -E "ERROR|runtime error|fuzz: |Timeout|out-of-memory" "$work/$t.log" | sed 's/^/  /' || true
    return 1
  fi
  local runs cov ft
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$work/$t.log" | grep -o '[0-9]*$' || echo '?')
  cov=$(grep -oE 'cov: [0-9]+' "$work/$t.log" | tail -1 | grep -o '[0-9]*' || echo '?')
  ft=$(grep -oE 'ft: [0-9]+' "$work/$t.log" | tail -1 | grep -o '[0-9]*' || echo '?')
  echo "fuzz.sh: $t: no finding in ${seconds} s: $runs executions, cov $cov, ft $ft"
}

failed=0
pids=()
names=()
for t in "${targets[@]}"; do
  run_one "$t" &
  pids+=($!)
  names+=("$t")
  if [ ${#pids[@]} -ge "$jobs" ]; then
    wait "${pids[0]}" || failed=1
    pids=("${pids[@]:1}")
    names=("${names[@]:1}")
  fi
done
for p in "${pids[@]}"; do wait "$p" || failed=1; done
[ $failed -eq 0 ] || { echo "fuzz.sh: error: a fuzz target found an input that fails (see above)" >&2; exit 1; }
