#!/usr/bin/env bash
# Constraint forces end to end (issue 15, docs/outputs.md "Constraint
# forces"): `eval` (JSON and text), the simulate and optimize CSVs, a problem
# file that bounds a constraint-force output, and the one-line error for a
# problem file that names a constraint-force column that is no output.
#
#   check_constraint_forces.sh BIODYN
set -uo pipefail
biodyn=$1
src=$(cd "$(dirname "$0")/../.." && pwd)
py=/usr/bin/python3
passed=0 failed=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; failed=$((failed + 1)); }
pass() { passed=$((passed + 1)); }

# eval: constraint_forces per constraint, force = multipliers for coincide,
# the pedal outputs consistent with each other (effective = F . tangent,
# index = effective / |F|), the same figures in the text.
if "$biodyn" eval bicycle_1dof --q theta4=30 --qd theta4=5 --u u_kl=10,u_hr=-5 --degrees --json >"$tmp/eval.json" 2>"$tmp/err"; then
  if "$py" - "$tmp/eval.json" <<'PY'; then pass; else fail "eval bicycle_1dof --json: constraint_forces"; fi
import json, math, sys
d = json.load(open(sys.argv[1]))
cf = {c["name"]: c for c in d["constraint_forces"]}
assert list(cf) == ["hip_l", "hip_r"], list(cf)
for c in cf.values():
    assert c["kind"] == "coincide" and c["unit"] == "N" and c["force"] == c["multipliers"], c
    assert c["columns"] == [c["name"] + "_x", c["name"] + "_y"], c
assert d["constraint_force_residual"] < 1e-12, d["constraint_force_residual"]
assert d["units"]["constraint_force_residual"] == "1"
out = {o["name"]: o["value"] for o in d["outputs"]}
t4 = d["q"][0]
for side, sign in (("l", 1), ("r", -1)):
    fx, fy = out["pedal_%s_x" % side], out["pedal_%s_y" % side]
    eff = sign * (-fx * math.sin(t4) + fy * math.cos(t4))
    assert abs(out["pedal_effective_" + side] - eff) < 1e-9 * max(1, abs(eff)), (side, eff)
    assert abs(out["pedal_effectiveness_" + side] - eff / math.hypot(fx, fy)) < 1e-12, side
    assert math.hypot(fx, fy) > 1, (fx, fy)  # the legs' weight at least
PY
  else
  fail "eval bicycle_1dof --json: exit $? ($(head -c 300 "$tmp/err"))"
fi
if "$biodyn" eval rowing_legs >"$tmp/eval.txt" 2>"$tmp/err" && grep -Eq '^  slider +-?[0-9.e+-]+ N$' "$tmp/eval.txt" &&
  grep -q 'constraint force residual' "$tmp/eval.txt"; then pass; else fail "eval rowing_legs text: no constraint forces"; fi

# simulate: the constraint-force columns after the outputs; the rower's
# slider multiplier is m3 q3'' (m3 = 51.6 kg) and equals the output.
if "$biodyn" simulate rowing_legs --u T_knee=100 --until knee_angle=120 --degrees --out "$tmp/run.csv" --json >"$tmp/sim.json" 2>"$tmp/err"; then
  if "$py" - "$tmp/run.csv" <<'PY'; then pass; else fail "simulate rowing_legs: constraint-force columns"; fi
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
head = rows[0]
assert head[-2:] == ["rail [N]", "slider [N]"], head[-4:]
i, j, a = head.index("slider [N]"), head.index("slider_force [N]"), head.index("q3_dd [m/s^2]")
r = head.index("rail [N]"), head.index("rail_force [N]")
assert len(rows) > 10
for row in rows[1:]:
    s = float(row[i])
    assert abs(s - float(row[j])) <= 1e-9 * max(1, abs(s)), row
    assert abs(s - 51.6 * float(row[a])) <= 1e-9 * max(1, abs(s)), row
    assert abs(float(row[r[0]]) - float(row[r[1]])) <= 1e-9 * max(1, abs(float(row[r[0]]))), row
PY
else
  fail "simulate rowing_legs: exit $? ($(head -c 300 "$tmp/err"))"
fi
if "$biodyn" simulate pendulum_chain_2 --t-end 0.1 --out "$tmp/open.csv" >/dev/null 2>"$tmp/err" &&
  ! head -1 "$tmp/open.csv" | grep -q ' \[N\]'; then pass; else fail "simulate pendulum_chain_2: a model without loops has no constraint-force columns"; fi

# optimize: a constraint-force output bounded in a problem file (the rower's
# seat may push the legs back with at most 150 N): the bound holds at every
# point and the CSV carries the multipliers.
cat >"$tmp/bounded.yaml" <<'YAML'
description: rowing stroke with the slider force bounded
model: rowing_legs
duration: 3
mesh: {intervals: 30, transcription: hermite-simpson}
periodic:
  q1: 0
  q1': 0
path:
  knee_angle: [null, 164 deg]
  slider_force: [-150, null]
objective:
  tracking:
    - {output: knee_angle, weight: 1000, phase: [0, 0.3333333333, 1], values: [50 deg, 164 deg, 50 deg]}
  effort: 1.0e-5
YAML
if "$biodyn" optimize "$tmp/bounded.yaml" --out "$tmp/bounded" --json --progress no >"$tmp/opt.json" 2>"$tmp/err"; then
  if "$py" - "$tmp/bounded.csv" "$tmp/bounded.sto" <<'PY'; then pass; else fail "optimize: bounded slider force"; fi
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
head = rows[0]
assert head[-2:] == ["rail [N]", "slider [N]"], head[-4:]
i, j = head.index("slider [N]"), head.index("slider_force [N]")
low = min(float(r[j]) for r in rows[1:])
assert low >= -150 - 1e-6, low
assert low < -149, low  # the bound is active
for r in rows[1:]:
    assert abs(float(r[i]) - float(r[j])) <= 1e-6 * max(1, abs(float(r[i]))), r
sto = open(sys.argv[2]).read()
assert "\tslider\n" in sto or "\tslider\t" in sto, "no slider column in the .sto"
PY
else
  fail "optimize bounded slider force: exit $? ($(head -c 300 "$tmp/err"))"
fi

# A constraint-force column named in a problem file: one line saying which
# output to declare.
sed -e 's/slider_force: \[-150, null\]/slider: [-150, null]/' "$tmp/bounded.yaml" >"$tmp/column.yaml"
"$biodyn" optimize "$tmp/column.yaml" --out "$tmp/column" >"$tmp/out" 2>"$tmp/err"
status=$?
if [ "$status" -eq 1 ] && [ "$(wc -l <"$tmp/err")" -eq 1 ] &&
  grep -Eq "column.yaml:[0-9]+:[0-9]+: error: 'slider' is a constraint force of model rowing_legs, not an output; declare one in the model file \(outputs: slider: \{expr: slider, unit: N\}\)" "$tmp/err"; then
  pass
else
  fail "problem file naming a constraint-force column: exit $status, '$(cat "$tmp/err")'"
fi

# The fastest revolution from rest (docs/results.md "Constraint forces"): the
# feet's work on the crank, l5 times the integral of the effective forces over
# the crank angle, equals the crank's kinetic energy at the end (the crank
# alone carries the resistance-free flywheel balance), and the figures there.
if "$biodyn" optimize "$src/models/problems/bicycle_1dof_min_time.yaml" --out "$tmp/fast" --progress no >/dev/null 2>"$tmp/err"; then
  if "$py" - "$tmp/fast.csv" <<'PY'; then pass; else fail "optimize bicycle_1dof_min_time: pedal forces over the revolution"; fi
import csv, math, sys
rows = list(csv.reader(open(sys.argv[1])))
head = [c.split(" [")[0] for c in rows[0]]
col = {k: [float(r[i]) for r in rows[1:]] for i, k in enumerate(head)}
th, w = col["theta4"], col["theta4_d"]
trap = lambda f: sum(0.5 * (f[i] + f[i + 1]) * (th[i + 1] - th[i]) for i in range(len(th) - 1))
l5, m5, r5 = 0.17, 1.70, 0.01
inertia = 2 * (m5 * (3 * r5**2 + l5**2) / 12 + m5 * (l5 / 2) ** 2)
work = {s: l5 * trap(col["pedal_effective_" + s]) for s in "lr"}
gain = 0.5 * inertia * (w[-1] ** 2 - w[0] ** 2)
assert abs(work["l"] + work["r"] - gain) < 1e-3 * gain, (work, gain)
assert abs(work["l"] - 10.28) < 0.01 and abs(work["r"] - 37.95) < 0.01, work
peak = max(math.hypot(x, y) for x, y in zip(col["pedal_l_x"], col["pedal_l_y"]))
assert abs(peak - 3146) < 1, peak
PY
else
  fail "optimize bicycle_1dof_min_time: exit $? ($(head -c 300 "$tmp/err"))"
fi

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
