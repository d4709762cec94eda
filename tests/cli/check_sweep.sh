#!/usr/bin/env bash
# biodyn sweep end to end: a sweep killed (SIGKILL) mid-way and restarted
# gives the same table, byte for byte, as an uninterrupted run, without
# redoing finished points; shards merged give the unsharded table; bad
# sweep files fail with one line naming file:line:col and the culprit.
set -uo pipefail
biodyn=$1
examples=${2:-}  # examples/sweeps: each file is checked by running its first point
passed=0 failed=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; failed=$((failed + 1)); }
pass() { passed=$((passed + 1)); }

# 16 cheap points: the rower's drive with constant knee torques, a short
# simulation each, one of them failing (the knee straightens and the loop
# cannot close beyond it... or not: either way the table records it).
cat >"$tmp/drive.yaml" <<'EOF'
name: drive
simulate: rowing_legs
degrees: true
fixed:
  t_end: 0.4
  until.knee_angle: 179
grid:
  u.T_knee: [50, 100, 150, 200]
  m3: {from: 40, to: 70, step: 10}
EOF

points() { find "$1/points" -name '*.json' 2>/dev/null | wc -l; }

# 1. Uninterrupted.
if "$biodyn" sweep "$tmp/drive.yaml" --out "$tmp/full" --jobs 2 >"$tmp/full.out" 2>"$tmp/full.err"; then
  if [ "$(points "$tmp/full")" -eq 16 ] && [ "$(wc -l <"$tmp/full/table.csv")" -eq 17 ] &&
    head -1 "$tmp/full/table.csv" | grep -q '^point \[1\],u.T_knee \[N m\],m3 \[kg\],status,' &&
    ! grep -q ',failed,' "$tmp/full/table.csv"; then
    pass
  else
    fail "uninterrupted sweep: expected 16 ok points and a 17-line table, got $(points "$tmp/full") points: $(head -3 "$tmp/full/table.csv")"
  fi
else
  fail "uninterrupted sweep: exit $? ($(tail -1 "$tmp/full.err"))"
fi

# 2. Killed with SIGKILL once at least 3 points are done, then restarted.
"$biodyn" sweep "$tmp/drive.yaml" --out "$tmp/resumed" --jobs 1 >/dev/null 2>"$tmp/killed.err" &
pid=$!
for _ in $(seq 1 2000); do
  [ "$(points "$tmp/resumed")" -ge 3 ] && break
  kill -0 $pid 2>/dev/null || break
  sleep 0.005
done
kill -KILL $pid 2>/dev/null
wait $pid 2>/dev/null  # status 137
before=$(points "$tmp/resumed")
if [ "$before" -ge 16 ] || [ "$before" -lt 1 ]; then
  fail "kill test: the sweep was not killed mid-way ($before of 16 points done); points too cheap?"
else
  # Finished points keep their files (same inode: not rewritten).
  ls -i "$tmp/resumed/points/"*.json | sort -k2 >"$tmp/inodes.before"
  if "$biodyn" sweep "$tmp/drive.yaml" --out "$tmp/resumed" --jobs 2 >/dev/null 2>"$tmp/resume.err"; then
    ran=$(grep -c ' done, ' "$tmp/resume.err")
    if ! cmp -s "$tmp/full/table.csv" "$tmp/resumed/table.csv"; then
      fail "kill test: resumed table differs from the uninterrupted one: $(diff "$tmp/full/table.csv" "$tmp/resumed/table.csv" | head -4)"
    elif ! grep -q "^sweep drive: $before of 16 points already done" "$tmp/resume.err"; then
      fail "kill test: restart did not report $before finished points: $(head -1 "$tmp/resume.err")"
    elif [ "$ran" -ne $((16 - before)) ]; then
      fail "kill test: restart ran $ran points, expected $((16 - before))"
    elif ! join -1 2 -2 2 "$tmp/inodes.before" <(ls -i "$tmp/resumed/points/"*.json | sort -k2) |
      awk '$2 != $3 { bad = 1 } END { exit bad }'; then
      fail "kill test: a finished point's file was rewritten"
    else
      pass
    fi
  else
    fail "kill test: restart failed: $(tail -1 "$tmp/resume.err")"
  fi
fi

# 3. A second run of a finished sweep runs nothing and writes the same table.
if "$biodyn" sweep "$tmp/drive.yaml" --out "$tmp/full" >/dev/null 2>"$tmp/again.err" &&
  grep -q "16 of 16 points already done in .*, 0 to run" "$tmp/again.err" && ! grep -q ' done, ' "$tmp/again.err"; then
  pass
else
  fail "rerun of a finished sweep: $(head -2 "$tmp/again.err")"
fi

# 4. Three shards (two sharing a folder, as on a cluster file system), merged.
ok_shards=1
for i in 1 2 3; do
  dir="$tmp/shard_a"
  [ $i -eq 3 ] && dir="$tmp/shard_b"
  "$biodyn" sweep "$tmp/drive.yaml" --out "$dir" --shard $i/3 >/dev/null 2>"$tmp/shard$i.err" || ok_shards=0
done
if [ $ok_shards -eq 0 ]; then
  fail "shards: a shard failed: $(cat "$tmp"/shard*.err | tail -1)"
elif [ "$(wc -l <"$tmp/shard_b/table_shard_3_of_3.csv")" -ne 6 ]; then
  fail "shards: shard 3/3 table has $(wc -l <"$tmp/shard_b/table_shard_3_of_3.csv") lines, expected 1 + 5"
elif ! "$biodyn" sweep --merge "$tmp/shard_a" "$tmp/shard_b" --out "$tmp/merged.csv" 2>"$tmp/merge.err"; then
  fail "shards: merge failed: $(cat "$tmp/merge.err")"
elif ! cmp -s "$tmp/full/table.csv" "$tmp/merged.csv"; then
  fail "shards: merged table differs: $(diff "$tmp/full/table.csv" "$tmp/merged.csv" | head -4)"
else
  pass
fi

# 5. A crashing or failing point is recorded, the others go on.
cat >"$tmp/partly.yaml" <<'EOF'
simulate: bicycle_1dof
fixed: {t_end: 0.05}
grid:
  d: [0.6, 0.9, 0.62]     # 0.9: the legs cannot reach the pedals
EOF
if "$biodyn" sweep "$tmp/partly.yaml" --out "$tmp/partly" >/dev/null 2>"$tmp/partly.err" &&
  [ "$(grep -c ',ok,' "$tmp/partly/table.csv")" -eq 2 ] &&
  grep -q '^2,0.9,failed,.*legs cannot reach the pedals' "$tmp/partly/table.csv"; then
  pass
else
  fail "failing point: $(cat "$tmp/partly/table.csv" 2>/dev/null | head -4) $(tail -1 "$tmp/partly.err")"
fi

# bad NAME SUBSTRING -- ARGS...: exit 1 (2: usage), one stderr line containing SUBSTRING.
bad() {
  local name=$1 status=$2 substring=$3; shift 4
  "$biodyn" "$@" >"$tmp/out" 2>"$tmp/err"
  local got=$?
  if [ "$got" -ne "$status" ]; then fail "$name: exit $got, expected $status ($(head -c 300 "$tmp/err"))"; return; fi
  if [ "$(wc -l <"$tmp/err")" -ne 1 ]; then fail "$name: stderr has $(wc -l <"$tmp/err") lines: $(cat "$tmp/err")"; return; fi
  if ! grep -Fq -- "$substring" "$tmp/err"; then fail "$name: stderr '$(cat "$tmp/err")' lacks '$substring'"; return; fi
  pass
}
# badfile NAME SUBSTRING TEXT: the sweep file TEXT is refused with SUBSTRING.
badfile() {
  printf '%s\n' "$3" >"$tmp/$1.yaml"
  bad "$1" 1 "$tmp/$1.yaml$2" -- sweep "$tmp/$1.yaml" --out "$tmp/bad_$1"
  [ -e "$tmp/bad_$1" ] && fail "$1: created the sweep folder"
}
badfile unknown_param ":3:3: error: unknown parameter 'dd' of model bicycle_1dof" $'simulate: bicycle_1dof\ngrid:\n  dd: [1, 2]'
badfile unknown_study ":1:8: error: unknown study 'efort'" $'study: efort\ngrid:\n  d: [1]'
badfile unknown_model ":1:11: error: unknown model 'bike'" $'simulate: bike\ngrid:\n  d: [1]'
badfile unknown_key ":2:1: error: unknown key 'gird'" $'simulate: bicycle_1dof\ngird:\n  d: [1]'
badfile empty_list ":3:6: error: grid 'd' has no values" $'simulate: bicycle_1dof\ngrid:\n  d: []'
badfile empty_grid ":2:7: error: grid: expected a mapping" $'simulate: bicycle_1dof\ngrid: {}'
badfile empty_range ":3:20: error: grid 'd': to < from" $'simulate: bicycle_1dof\ngrid:\n  d: {from: 1, to: 0, step: 0.1}'
badfile not_number ":3:10: error: grid 'd': 'abc' is not a finite number" $'simulate: bicycle_1dof\ngrid:\n  d: [1, abc]'
badfile yaml_syntax ":3:6: error: malformed YAML: this bracket is never closed (end of sequence flow not found)" $'simulate: bicycle_1dof\ngrid:\n  d: [1, 2\n'
badfile no_target ":1:1: error: no study: or simulate:" $'grid:\n  d: [1]'
badfile both_lists ":4:9: error: give either grid: or points:" $'simulate: bicycle_1dof\ngrid:\n  d: [1]\npoints: [{d: 1}]'
badfile point_missing ":4:5: error: this point does not set 'xi'" $'simulate: bicycle_1dof\npoints:\n  - {d: 0.6, xi: 1}\n  - {d: 0.7}'
badfile set_on_simulate ":3:3: error: 'set.steps': study options (set.KEY) need 'study:'" $'simulate: bicycle_1dof\ngrid:\n  set.steps: [1]'
badfile unknown_coordinate ":3:3: error: unknown coordinate 'q9' of model rowing_legs" $'simulate: rowing_legs\ngrid:\n  q.q9: [1]'
badfile unknown_event ":3:3: error: unknown output 'knee' of model rowing_legs" $'simulate: rowing_legs\nfixed:\n  until.knee: 1\ngrid:\n  t_end: [1]'
badfile fixed_and_varied ":5:3: error: 'd' is both fixed and varied" $'simulate: bicycle_1dof\nfixed:\n  d: 0.6\ngrid:\n  d: [0.6]'
badfile unknown_preset ":2:9: error: unknown preset 'sideways' of model bicycle_1dof" $'simulate: bicycle_1dof\npreset: sideways\ngrid:\n  d: [0.6]'
bad missing_file 1 "nosuch.yaml:1:1: error: cannot read the sweep file: no such file" -- sweep "$tmp/nosuch.yaml"
bad bad_shard 2 "--shard: expected I/N" -- sweep "$tmp/drive.yaml" --shard 4/3
bad bad_jobs 2 "--jobs: expected a whole number" -- sweep "$tmp/drive.yaml" --jobs 0
sed 's/step: 10/step: 15/' "$tmp/drive.yaml" >"$tmp/changed.yaml"
bad other_sweep 1 "holds the results of another sweep" -- sweep "$tmp/changed.yaml" --out "$tmp/full"
bad merge_missing 1 "points have no result in these folders (first: point 3)" -- sweep --merge "$tmp/shard_a"
bad merge_other 1 "holds another sweep" -- sweep --merge "$tmp/full" "$tmp/partly"

# degrees: true converts a bare angle once and leaves one written with deg
# or pi alone: the three ways of writing 30 deg give the same varied value
# (in rad, in the table) and the same simulation.
cat >"$tmp/degrees.yaml" <<'EOF'
simulate: four_bar
degrees: true
fixed:
  t_end: 0.05
grid:
  q.theta1: [30, 30 deg, pi/6]
columns: [t_end, q.0, energy_final]
EOF
if "$biodyn" sweep "$tmp/degrees.yaml" --out "$tmp/degrees" >/dev/null 2>"$tmp/degrees.err"; then
  # The same to rounding (30 * pi/180 in double may differ from the double
  # nearest pi/6 by one unit in the last place).
  if python3 - "$tmp/degrees/table.csv" <<'PY'; then
import csv, math, sys
rows = list(csv.reader(open(sys.argv[1])))[1:]
values = [[float(c) for c in (r[1], r[3], r[4], r[5])] for r in rows]
ok = len(values) == 3 and all(abs(v[0] - math.pi / 6) < 1e-15 for v in values) and all(
    abs(a - b) <= 1e-12 * max(1.0, abs(a)) for v in values for a, b in zip(v, values[0]))
sys.exit(0 if ok else 1)
PY
    pass
  else
    fail "degrees: expected three equal rows with q.theta1 = pi/6, got: $(tail -n +2 "$tmp/degrees/table.csv" | tr '\n' ' ')"
  fi
else
  fail "degrees sweep: $(tail -1 "$tmp/degrees.err")"
fi

# The shipped examples: valid files, and their first point runs (shard 1 of
# a million is point 1 alone).
for file in "$examples"/*.yaml; do
  [ -f "$file" ] || continue
  name=$(basename "$file" .yaml)
  if "$biodyn" sweep "$file" --out "$tmp/example_$name" --shard 1/1000000 >/dev/null 2>"$tmp/example.err" &&
    grep -q '^1,.*,ok,' "$tmp/example_$name/table_shard_1_of_1000000.csv"; then
    pass
  else
    fail "example $name: $(tail -1 "$tmp/example.err") $(tail -1 "$tmp/example_$name/table_shard_1_of_1000000.csv" 2>/dev/null)"
  fi
done

echo "check_sweep: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
