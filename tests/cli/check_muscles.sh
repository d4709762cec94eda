#!/usr/bin/env bash
# biodyn simulate with muscles (tests/models/muscle_arm.yaml, loaded at run
# time): excitations given like any input, the muscle columns in the CSV with
# their units, the energy balance with the muscles' work, and an excitation
# outside [0, 1] refused in one line.
# Usage: check_muscles.sh BIODYN
set -uo pipefail
biodyn=$1
src=$(cd "$(dirname "$0")/../.." && pwd)
passed=0 failed=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; failed=$((failed + 1)); }
pass() { passed=$((passed + 1)); }
export BIODYN_CACHE_DIR=$tmp/cache
model=$src/tests/models/muscle_arm.yaml

if "$biodyn" simulate "$model" --q elbow=1 --u flexor=0.6,extensor=0.2,to_hand=0.1 --t-end 0.3 --interval 0.01 \
    --rtol 1e-10 --atol 1e-12 --out "$tmp/run.csv" --plot "$tmp/run.png" --json >"$tmp/run.json" 2>"$tmp/run.err"; then
  pass
  header=$(head -1 "$tmp/run.csv")
  for cell in "flexor [1]" "to_hand [1]" "flexor_activation [1]" "flexor_tendon_force [N]" "extensor_fiber_length [m]" \
              "to_hand_power [W]" "work [J]"; do
    [[ ",$header," == *",$cell,"* ]] && pass || fail "no column '$cell' in: $header"
  done
  [ "$(awk -F, 'NR == 1 { n = NF } NF != n { bad = 1 } END { print bad + 0 }' "$tmp/run.csv")" -eq 0 ] && pass ||
    fail "rows of different lengths"
  python3 - "$tmp/run.json" "$tmp/run.csv" <<'PY' && pass || fail "energy balance or activations: $(cat "$tmp/run.json")"
import csv, json, sys
out = json.load(open(sys.argv[1]))
assert out["energy_balance_error"] < 1e-7 * max(1.0, abs(out["work"])), out["energy_balance_error"]
assert abs(out["work"]) > 0.01, out["work"]  # the muscles did work
rows = list(csv.DictReader(open(sys.argv[2])))
first, last = rows[0], rows[-1]
assert abs(float(first["flexor_activation [1]"]) - 0.6) < 1e-12  # starts at its excitation
assert float(last["flexor [1]"]) == 0.6  # the input column holds the excitation
assert float(last["flexor_tendon_force [N]"]) > 0
PY
else
  fail "simulate with muscles: $(cat "$tmp/run.err")"
fi

# eval at the same state: the muscles at steady state, as simulate starts.
if "$biodyn" eval "$model" --q elbow=1 --u flexor=0.6,extensor=0.2,to_hand=0.1 --json >"$tmp/eval.json" 2>"$tmp/eval.err"; then
  python3 - "$tmp/eval.json" "$tmp/run.csv" <<'PY' && pass || fail "eval with muscles: $(head -c 600 "$tmp/eval.json")"
import csv, json, sys
out = json.load(open(sys.argv[1]))
first = next(csv.DictReader(open(sys.argv[2])))
flexor = out["muscles"][0]
assert flexor["name"] == "flexor" and flexor["activation"] == 0.6, flexor
assert abs(flexor["tendon_force"] - float(first["flexor_tendon_force [N]"])) < 1e-9 * abs(flexor["tendon_force"])
assert abs(out["qdd"][0] - float(first["elbow_dd [rad/s^2]"])) < 1e-9 * max(1, abs(out["qdd"][0])), out["qdd"]
assert out["units"]["muscles.tendon_force"] == "N"
PY
else
  fail "eval with muscles: $(cat "$tmp/eval.err")"
fi

"$biodyn" simulate "$model" --u flexor=1.5 --t-end 0.1 --out "$tmp/bad.csv" >"$tmp/bad.out" 2>"$tmp/bad.err"
status=$?
[ "$status" -eq 1 ] && [ "$(wc -l <"$tmp/bad.err")" -eq 1 ] && grep -q "muscle 'flexor': excitation 1.5 is outside \[0, 1\]" "$tmp/bad.err" &&
  pass || fail "excitation 1.5: exit $status, $(cat "$tmp/bad.err")"

# optimize on a shipped muscle model: a few iterations of the rower's stroke
# do not converge (exit 1, one line), and the last iterate's table has each
# muscle's activation and tendon force beside its excitation.
sed -e 's/^mesh: {intervals: 100/mesh: {intervals: 4/' "$src/models/problems/rowing_legs_muscles_stroke.yaml" >"$tmp/stroke.yaml"
echo 'solver: {max_iterations: 3}' >>"$tmp/stroke.yaml"
"$biodyn" optimize "$tmp/stroke.yaml" --out "$tmp/stroke" --progress no >"$tmp/stroke.out" 2>"$tmp/stroke.err"
status=$?
if [ "$status" -eq 1 ] && [ "$(wc -l <"$tmp/stroke.err")" -eq 1 ] && grep -q "did not converge" "$tmp/stroke.err" &&
  python3 - "$tmp/stroke.partial.csv" <<'PY'; then
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
head = rows[0].keys()
for muscle in ("vasti", "glut_max"):
    for column in (muscle + " [1]", muscle + "_activation [1]", muscle + "_tendon_force [N]"):
        assert column in head, (column, list(head))
    assert all(0 <= float(r[muscle + "_activation [1]"]) <= 1 for r in rows)
    assert all(math.isfinite(float(r[muscle + "_tendon_force [N]"])) for r in rows)
PY
  pass
else
  fail "optimize with muscles: exit $status, $(cat "$tmp/stroke.err")"
fi

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
