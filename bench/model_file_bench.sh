#!/usr/bin/env bash
# A user's own model, timed (issue 12). In a built tree (BUILD_DIR, default
# build/ in the source tree):
#   (a) drop a new 3-coordinate model file into models/, rebuild (all
#       targets, as scripts/build.sh does), first
#       `biodyn eval` of it: wall time and the build steps ninja ran; then
#       change one model file and rebuild (steps, wall time). The new file
#       is removed, the changed one restored and the tree rebuilt at the end.
#   (b) `biodyn eval FILE.yaml` the first time (empty cache: generate,
#       compile, load) and cached, against `biodyn eval` of the same model
#       built in (medians of N runs, default 20).
#
#   bench/model_file_bench.sh [BUILD_DIR]     (prints a table; measures, never fails on timing)
#   BIODYN_BENCH_SKIP_DROP=1 skips (a).
set -euo pipefail
src="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$src/build}"
runs="${BIODYN_BENCH_RUNS:-20}"
biodyn="$build/cli/biodyn"
gen="$build/generator/biodyn-gen"
tmp=$(mktemp -d)
new_model="$src/models/pendulum_chain_3.yaml"
dropped= changed=
cleanup() {
  [ -n "$changed" ] && cp "$tmp/four_bar.yaml.orig" "$src/models/four_bar.yaml"
  [ -n "$dropped" ] && rm -f "$new_model"
  [ -n "$dropped$changed" ] && ninja -C "$build" >/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
now() { date +%s.%N; }
elapsed() { python3 -c "print(f'{$2 - $1:.2f}')"; }

if [ -z "${BIODYN_BENCH_SKIP_DROP:-}" ]; then
  [ -e "$new_model" ] && { echo "model_file_bench: $new_model exists already"; exit 1; }
  ninja -C "$build" >/dev/null
  "$gen" chain 3 --out "$tmp/pendulum_chain_3.yaml"
  t0=$(now)
  cp "$tmp/pendulum_chain_3.yaml" "$new_model"
  dropped=1
  ninja -C "$build" >"$tmp/drop.log"
  "$biodyn" eval pendulum_chain_3 --q q1=0.1 >/dev/null
  t1=$(now)
  drop_steps=$(grep -c '^\[' "$tmp/drop.log" || true)
  echo "(a) new 3-coordinate model file -> first biodyn eval: $(elapsed "$t0" "$t1") s, $drop_steps build steps:"
  sed -n 's/^\[[0-9]*\/[0-9]*\] /      /p' "$tmp/drop.log"
  # A changed model file (a comment: new source hash, new kernels' text).
  cp "$src/models/four_bar.yaml" "$tmp/four_bar.yaml.orig"
  changed=1
  t0=$(now)
  echo "# changed by bench/model_file_bench.sh" >>"$src/models/four_bar.yaml"
  ninja -C "$build" >"$tmp/change.log"
  t1=$(now)
  echo "    change models/four_bar.yaml -> rebuilt: $(elapsed "$t0" "$t1") s, $(grep -c '^\[' "$tmp/change.log" || true) steps:"
  sed -n 's/^\[[0-9]*\/[0-9]*\] /      /p' "$tmp/change.log"
fi

# (b) A model file at run time, against the same model built in.
cp "$src/models/four_bar.yaml" "$tmp/my_model.yaml"
export BIODYN_CACHE_DIR="$tmp/cache"
state=(--q theta1=0.3 --qd theta1=1.5)
# median RUNS COMMAND...: medians over RUNS runs of the wall time and of the
# CPU time (user + system of the child: less disturbed by a loaded machine), ms.
median() {
  python3 - "$@" <<'PY'
import resource, statistics, subprocess, sys, time
runs, cmd = int(sys.argv[1]), sys.argv[2:]
wall, cpu = [], []
for _ in range(runs):
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    wall.append((time.perf_counter() - t0) * 1000)
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu.append((r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime) * 1000)
print(f"{statistics.median(wall):.1f} {statistics.median(cpu):.1f}")
PY
}
read -r first_wall first_cpu <<<"$(median 1 "$biodyn" eval "$tmp/my_model.yaml" "${state[@]}")"
echo "(b) biodyn eval my_model.yaml (four_bar), first time (generate + compile + load): wall $first_wall ms, CPU $first_cpu ms"
read -r cached_wall cached_cpu <<<"$(median "$runs" "$biodyn" eval "$tmp/my_model.yaml" "${state[@]}")"
read -r builtin_wall builtin_cpu <<<"$(median "$runs" "$biodyn" eval four_bar "${state[@]}")"
echo "    cached: wall $cached_wall ms, CPU $cached_cpu ms; the built-in four_bar: wall $builtin_wall ms, CPU $builtin_cpu ms"
echo "    difference: wall $(python3 -c "print(f'{$cached_wall - $builtin_wall:.1f}')") ms, CPU $(python3 -c "print(f'{$cached_cpu - $builtin_cpu:.1f}')") ms (medians of $runs runs; load average $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores)"
