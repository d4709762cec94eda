#!/usr/bin/env bash
# Finite in, finite out (issue 10, item 3): parameter overrides are checked as
# the generator checks the defaults (positive masses and inertias, the
# model's checks), a computation that turns non-finite stops with one line
# naming the quantity, the state and the time, and no NaN, infinity or null
# reaches a CSV, .sto, JSON or table cell.
set -uo pipefail
biodyn=$1
src=$(cd "$(dirname "$0")/../.." && pwd)
passed=0 failed=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

fail() { echo "FAIL: $*"; failed=$((failed + 1)); }
pass() { passed=$((passed + 1)); }

# bad NAME SUBSTRING -- ARGS...: exit 1, one stderr line containing SUBSTRING, empty stdout.
bad() {
  local name=$1 substring=$2; shift 3
  "$biodyn" "$@" >"$tmp/out" 2>"$tmp/err"
  local got=$?
  if [ "$got" -ne 1 ]; then fail "$name: exit $got, expected 1 ($(head -c 300 "$tmp/err"))"; return; fi
  if [ "$(wc -l <"$tmp/err")" -ne 1 ]; then fail "$name: stderr has $(wc -l <"$tmp/err") lines"; return; fi
  if ! grep -Fq -- "$substring" "$tmp/err"; then fail "$name: stderr '$(cat "$tmp/err")' lacks '$substring'"; return; fi
  if [ -s "$tmp/out" ]; then fail "$name: printed to stdout"; return; fi
  pass
}

# no_non_finite NAME FILES...: none of the files holds nan, inf or null.
no_non_finite() {
  local name=$1; shift
  for f in "$@"; do
    [ -e "$f" ] || continue
    if grep -Eiq '(^|[^a-z])(-?nan|-?inf(inity)?|null)([^a-z]|$)' "$f"; then
      fail "$name: $f holds a non-finite value: $(grep -Eim1 '(nan|inf|null)' "$f" | head -c 200)"
      return
    fi
  done
  pass
}

# 1. Overrides are checked as the generator checks the defaults.
bad mass_zero "segment 'shank' mass (m1) must be positive" -- eval rowing_legs --param m1=0
bad mass_negative "invalid parameters (m1 = -1 kg): segment 'shank' mass (m1) must be positive" -- eval rowing_legs --param m1=-1
bad inertia_zero "segment 'thigh' inertia (I2) must be positive" -- eval rowing_legs --param I2=0
bad length_zero "invalid parameters (L1 = 0 m): the shank length L1 must be positive" -- eval rowing_legs --param L1=0
bad length_zero_simulate "the thigh length L2 must be positive" -- simulate rowing_legs --param L2=0 --t-end 0.1 --out "$tmp/l2.csv"
[ -e "$tmp/l2.csv" ] && fail "length_zero_simulate wrote $tmp/l2.csv" || pass
bad cyclist_mass "segment 'thigh_l' mass" -- eval bicycle_1dof --param m1=0
bad cyclist_3dof_mass "segment 'calf_l' mass (m2) must be positive" -- eval bicycle_3dof --param m2=-2
bad four_bar_mass "must be positive" -- eval four_bar --param m1=0
# A value that passes is still accepted.
if "$biodyn" eval rowing_legs --param m1=7,L1=0.45 --json >"$tmp/ok.json" 2>"$tmp/err" &&
  /usr/bin/python3 -c "import json, sys; p = {x['name']: x['value'] for x in json.load(open(sys.argv[1]))['parameters']}; assert p['m1'] == 7.0" "$tmp/ok.json"; then
  pass
else
  fail "valid override: $(head -c 300 "$tmp/err")"
fi

# 2. Non-finite results stop with the quantity, the state (and the time).
bad eval_huge_rate "the acceleration theta4'' is not finite" -- eval bicycle_1dof --qd theta4=1e308
bad eval_huge_rate_json "is not finite" -- eval bicycle_1dof --qd theta4=1e308 --json
bad eval_huge_gravity "is not finite" -- eval bicycle_1dof --param g=1e308
bad eval_huge_input "is not finite" -- eval bicycle_1dof --u u_hl=1e308 --json
bad eval_state_named "theta4' = 1e+308" -- eval bicycle_1dof --qd theta4=1e308
bad simulate_huge_torque "at t = " -- simulate bicycle_1dof --u u_hl=1e308 --t-end 0.5 --out "$tmp/torque.csv"
no_non_finite simulate_huge_torque_files "$tmp"/torque*
cat >"$tmp/huge.yaml" <<'YAML'
model: bicycle_1dof
inputs:
  u_hl: {table: linear, breaks: [0, 0.1, 0.2], values: [0, 1e300, 1e308]}
YAML
"$biodyn" simulate bicycle_1dof --inputs "$tmp/huge.yaml" --t-end 0.5 --out "$tmp/sched.csv" >"$tmp/out" 2>"$tmp/err"
if [ $? -eq 1 ] && [ "$(wc -l <"$tmp/err")" -eq 1 ]; then pass; else fail "huge schedule: $(head -c 300 "$tmp/err")"; fi
no_non_finite huge_schedule_files "$tmp"/sched*

# 3. optimize: a huge initial rate is refused before Ipopt starts.
sed -e "s/theta4': 0/theta4': 1e300/" -e 's/intervals: 100/intervals: 10/' \
  "$src/models/problems/bicycle_1dof_min_time.yaml" >"$tmp/rate.yaml"
"$biodyn" optimize "$tmp/rate.yaml" --out "$tmp/rate" --progress no >"$tmp/out" 2>"$tmp/err"
if [ $? -eq 1 ] && [ "$(wc -l <"$tmp/err")" -eq 1 ] && grep -q "not finite" "$tmp/err"; then
  pass
else
  fail "optimize huge rate: $(head -c 300 "$tmp/err")"
fi
no_non_finite optimize_huge_rate_files "$tmp"/rate.csv "$tmp"/rate.sto "$tmp"/rate.json

# 4. A sweep grid over the whole double range: finite grid values, failed
# points with their message, no non-finite cell.
cat >"$tmp/range.yaml" <<'YAML'
name: range
simulate: rowing_legs
fixed: {t_end: 0.05}
grid:
  g: {from: -1.7976931348623157e308, to: 1.7976931348623157e308, count: 3}
YAML
"$biodyn" sweep "$tmp/range.yaml" --out "$tmp/range" >/dev/null 2>"$tmp/range.err"
if [ -f "$tmp/range/table.csv" ] && [ "$(wc -l <"$tmp/range/table.csv")" -eq 4 ] &&
  grep -q '^1,-1.7976931348623157e+308,failed,' "$tmp/range/table.csv" &&
  grep -q '^2,0,ok,' "$tmp/range/table.csv" &&
  grep -q '^3,1.7976931348623157e+308,failed,.*not finite' "$tmp/range/table.csv"; then
  pass
else
  fail "sweep over the double range: $(head -4 "$tmp/range/table.csv" 2>/dev/null) $(tail -1 "$tmp/range.err")"
fi
no_non_finite sweep_range_table "$tmp/range/table.csv" "$tmp"/range/points/*.json

echo "check_finite: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
