#!/usr/bin/env bash
# Model files on the command line (loaded at run time): the same figures as
# the built-in model, a second call compiles nothing, two processes loading
# one new file at once compile it once and both succeed, an unwritable cache
# falls back, and bad files give one line each.
# Usage: check_load_model.sh BIODYN CXX (the compiler of biodyn's build)
set -uo pipefail
biodyn=$1
cxx=$2
src=$(cd "$(dirname "$0")/../.." && pwd)
passed=0 failed=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; failed=$((failed + 1)); }
pass() { passed=$((passed + 1)); }

# The compiler, counting its runs (the loader starts it by path, no shell).
cat >"$tmp/counting-cxx" <<EOF
#!/bin/sh
echo run >>"$tmp/compiles"
exec "$cxx" "\$@"
EOF
chmod +x "$tmp/counting-cxx"
export BIODYN_CXX=$tmp/counting-cxx BIODYN_CACHE_DIR=$tmp/cache
compiles() { [ -f "$tmp/compiles" ] && wc -l <"$tmp/compiles" || echo 0; }

mkdir -p "$tmp/models"
cp "$src/models/four_bar.yaml" "$tmp/models/my_linkage.yaml"
state=(--q theta1=0.3 --qd theta1=1.5 --u tau=2)

# Two processes load one new file at once: one compile, both succeed, and
# both print what the built-in model prints.
"$biodyn" eval "$tmp/models/my_linkage.yaml" "${state[@]}" --json >"$tmp/a.json" 2>"$tmp/a.err" &
pid_a=$!
"$biodyn" eval "$tmp/models/my_linkage.yaml" "${state[@]}" --json >"$tmp/b.json" 2>"$tmp/b.err" &
pid_b=$!
wait $pid_a && status_a=0 || status_a=$?
wait $pid_b && status_b=0 || status_b=$?
[ "$status_a" -eq 0 ] && [ "$status_b" -eq 0 ] && pass || fail "concurrent loads: exit $status_a, $status_b ($(cat "$tmp/a.err" "$tmp/b.err"))"
[ "$(compiles)" -eq 1 ] && pass || fail "concurrent loads compiled $(compiles) times, expected once"
"$biodyn" eval four_bar "${state[@]}" --json >"$tmp/builtin.json"
cmp -s "$tmp/a.json" "$tmp/builtin.json" && cmp -s "$tmp/b.json" "$tmp/builtin.json" && pass ||
  fail "eval of the model file differs from the built-in four_bar: $(diff "$tmp/a.json" "$tmp/builtin.json" | head -5)"

# Cached: nothing compiled; relative paths and the other commands work too.
(cd "$tmp/models" && "$biodyn" describe my_linkage.yaml >"$tmp/describe.txt") && grep -q theta1 "$tmp/describe.txt" && pass ||
  fail "describe of a relative model file"
"$biodyn" simulate "$tmp/models/my_linkage.yaml" --t-end 0.05 --json >"$tmp/sim.json" && grep -q '"t_end"\|"time"' "$tmp/sim.json" && pass ||
  fail "simulate a model file"
[ "$(compiles)" -eq 1 ] && pass || fail "cached calls compiled ($(compiles) runs)"

# An edited file: new kernels (one more compile), other figures.
sed 's/l1: {value: [0-9.]*/l1: {value: 0.35/' "$tmp/models/my_linkage.yaml" >"$tmp/models/edited.yaml"
mv "$tmp/models/edited.yaml" "$tmp/models/my_linkage.yaml"
"$biodyn" eval "$tmp/models/my_linkage.yaml" "${state[@]}" --json >"$tmp/edited.json" 2>"$tmp/edited.err" && pass ||
  fail "eval of the edited file: $(cat "$tmp/edited.err")"
[ "$(compiles)" -eq 2 ] && pass || fail "the edited file compiled $(( $(compiles) - 1 )) times, expected once"
cmp -s "$tmp/edited.json" "$tmp/builtin.json" && fail "the edited file gives the old figures" || pass

# An unwritable cache: a temporary folder instead, said in one note.
mkdir "$tmp/tmpdir"
TMPDIR=$tmp/tmpdir BIODYN_CACHE_DIR=/proc/biodyn-cache "$biodyn" eval "$src/models/pendulum_chain_1.yaml" >/dev/null 2>"$tmp/note" &&
  [ "$(cat "$tmp/note")" = "biodyn: note: the model cache '/proc/biodyn-cache' is not writable; using '$tmp/tmpdir/biodyn-cache-$(id -u)'" ] &&
  pass || fail "unwritable cache: $(cat "$tmp/note")"

# bad NAME SUBSTRING -- ARGS...: exit 1 and one stderr line containing SUBSTRING.
bad() {
  local name=$1 substring=$2; shift 3
  "$biodyn" "$@" >"$tmp/out" 2>"$tmp/err"
  local got=$?
  [ "$got" -eq 1 ] || { fail "$name: exit $got, expected 1"; return; }
  [ "$(wc -l <"$tmp/err")" -eq 1 ] || { fail "$name: stderr has $(wc -l <"$tmp/err") lines: $(cat "$tmp/err")"; return; }
  grep -Fq -- "$substring" "$tmp/err" || { fail "$name: stderr '$(cat "$tmp/err")' lacks '$substring'"; return; }
  pass
}
printf 'name: broken\nplanar: true\ncoordinates:\n  q: {unit: rad, independent: yes please}\n' >"$tmp/models/broken.yaml"
bad missing_file "biodyn: error: model file '$tmp/none.yaml' not found" -- eval "$tmp/none.yaml"
bad folder "is a folder, not a model file" -- eval "$tmp/models/"
bad file_with_errors "$tmp/models/broken.yaml:4:" -- describe "$tmp/models/broken.yaml"
BIODYN_CXX=$tmp/no-compiler bad missing_compiler "cannot run the C++ compiler '$tmp/no-compiler'" -- eval "$src/models/pendulum_chain_1.yaml"
BIODYN_GEN=$tmp/no-generator bad missing_generator "cannot run the generator '$tmp/no-generator'" -- eval "$src/models/pendulum_chain_2.yaml"

echo "check_load_model: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
