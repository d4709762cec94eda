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
t0=$(now)
"$biodyn" eval "$tmp/my_model.yaml" "${state[@]}" >/dev/null
t1=$(now)
echo "(b) biodyn eval my_model.yaml, first time (generate + compile + load): $(elapsed "$t0" "$t1") s"
median() {  # median wall time (ms) of $runs runs of the command
  for _ in $(seq "$runs"); do
    local a b
    a=$(now)
    "$@" >/dev/null
    b=$(now)
    python3 -c "print(($b - $a) * 1000)"
  done | sort -g | awk '{v[NR] = $1} END {print (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2)}'
}
cached=$(median "$biodyn" eval "$tmp/my_model.yaml" "${state[@]}")
builtin=$(median "$biodyn" eval four_bar "${state[@]}")
printf '    cached: %.1f ms, the built-in four_bar: %.1f ms, difference %.1f ms (medians of %d runs)\n' \
  "$cached" "$builtin" "$(python3 -c "print($cached - $builtin)")" "$runs"
