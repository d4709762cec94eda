#!/usr/bin/env bash
# End-to-end checks of the biodyn CLI: what a user types, what they get.
# Good commands must succeed with the expected content; bad ones must fail
# with exit status 1 (2 for a malformed command line) and exactly one line on
# stderr that names the culprit.
set -uo pipefail
biodyn=$1
src=$(cd "$(dirname "$0")/../.." && pwd)
py=/usr/bin/python3
passed=0 failed=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

fail() { echo "FAIL: $*"; failed=$((failed + 1)); }

# ok NAME REGEX -- ARGS...: exit 0 and stdout matches REGEX.
ok() {
  local name=$1 regex=$2; shift 3
  if ! "$biodyn" "$@" >"$tmp/out" 2>"$tmp/err"; then fail "$name: exit $? ($(head -c 300 "$tmp/err"))"; return; fi
  if ! grep -Eq -- "$regex" "$tmp/out"; then fail "$name: output does not match /$regex/"; return; fi
  passed=$((passed + 1))
}

# bad NAME STATUS SUBSTRING -- ARGS...: exit STATUS, one stderr line containing SUBSTRING, empty stdout.
bad() {
  local name=$1 status=$2 substring=$3; shift 4
  "$biodyn" "$@" >"$tmp/out" 2>"$tmp/err"
  local got=$?
  if [ "$got" -ne "$status" ]; then fail "$name: exit $got, expected $status"; return; fi
  if [ "$(wc -l <"$tmp/err")" -ne 1 ]; then fail "$name: stderr has $(wc -l <"$tmp/err") lines"; return; fi
  if ! grep -Fq -- "$substring" "$tmp/err"; then fail "$name: stderr '$(cat "$tmp/err")' lacks '$substring'"; return; fi
  if [ -s "$tmp/out" ]; then fail "$name: printed to stdout"; return; fi
  passed=$((passed + 1))
}

ok models 'rowing_legs' -- models
ok models_json '"model": "four_bar"' -- models --json
ok describe 'T_knee' -- describe rowing_legs
ok describe_ops 'reduced_forcing +[0-9]+ -> +[0-9]+' -- describe rowing_legs
ok describe_json '"operation_counts"' -- describe four_bar --json
ok eval_text 'constraint residual' -- eval rowing_legs --q q1=1.0 --qd q1=-0.5 --u T_knee=100

# The issue's example: all keys present, the loop closed to 1e-12.
if "$biodyn" eval rowing_legs --q q1=1.0 --qd q1=-0.5 --u T_knee=100 --json >"$tmp/eval.json" 2>"$tmp/err"; then
  if "$py" - "$tmp/eval.json" <<'PY'
import json, math, sys
d = json.load(open(sys.argv[1]))
keys = ["model", "coordinates", "q", "qd", "qdd", "inputs", "reduced_mass_matrix", "reduced_forcing",
        "reduced_input_matrix", "g_matrix", "energy", "outputs", "constraint_residual", "units"]
missing = [k for k in keys if k not in d]
assert not missing, f"missing keys {missing}"
assert d["coordinates"] == [{"name": "q1", "unit": "rad", "independent": True},
                            {"name": "q2", "unit": "rad", "independent": False},
                            {"name": "q3", "unit": "m", "independent": False}], d["coordinates"]
assert d["inputs"] == [{"name": "T_knee", "unit": "N m"}] and d["units"]["q"] == ["rad", "rad", "m"]
q1, q2, q3 = d["q"]
L1, L2 = 0.421, 0.432
assert abs(L1 * math.sin(q1) - L2 * math.cos(q2)) < 1e-12 and abs(q3 - L1 * math.cos(q1) - L2 * math.sin(q2)) < 1e-12
assert d["constraint_residual"] <= 1e-12
assert set(d["energy"]) >= {"kinetic", "potential", "total"}
assert abs(d["energy"]["total"] - d["energy"]["kinetic"] - d["energy"]["potential"]) < 1e-12
assert len(d["g_matrix"]) == 1 and len(d["g_matrix"][0]) == 1
outputs = {o["name"]: o["value"] for o in d["outputs"]}
assert abs(outputs["knee_angle"] - (math.pi / 2 + q2 - q1)) < 1e-12
PY
  then passed=$((passed + 1)); else fail "eval_json: content"; fi
else fail "eval_json: exit status"; fi

# --degrees reads angles in degrees: 1 rad given as 57.29... deg gives the same state.
"$biodyn" eval rowing_legs --q q1=1.0 --qd q1=-0.5 --json >"$tmp/rad.json"
"$biodyn" eval rowing_legs --q q1=57.295779513082323 --qd q1=-28.647889756541161 --degrees --json >"$tmp/deg.json"
if "$py" -c "
import json,sys
a=json.load(open('$tmp/rad.json'));b=json.load(open('$tmp/deg.json'))
assert all(abs(x-y)<1e-12 for x,y in zip(a['q']+a['qdd'],b['q']+b['qdd']))"; then passed=$((passed + 1)); else fail "degrees"; fi

# Parameters and presets change the result.
ok param '"m3",' -- eval rowing_legs --q q1=1.0 --param m3=60 --json
if "$biodyn" eval rowing_legs --q q1=1.0 --param m3=60 --json | "$py" -c "
import json, sys
p = {x['name']: x for x in json.load(sys.stdin)['parameters']}
assert p['m3']['value'] == 60.0 and p['m3']['unit'] == 'kg', p['m3']"; then passed=$((passed + 1)); else fail "param value"; fi

bad no_command 2 "no command" --
bad unknown_command 2 "unknown command 'evaluate'" -- evaluate rowing_legs
bad unknown_model 1 "unknown model 'rowing'" -- eval rowing
bad unknown_option 2 "unknown option '--velocity'" -- eval rowing_legs --velocity q1=1
bad missing_value 2 "--q needs a value" -- eval rowing_legs --q
bad unknown_coordinate 1 "unknown coordinate 'q9' of model rowing_legs" -- eval rowing_legs --q q9=1
bad dependent_coordinate 1 "rowing_legs: 'q2' is not an independent coordinate (did you mean q1?)" -- eval rowing_legs --q q2=1
bad bad_value 1 "'abc' is not a finite number" -- eval rowing_legs --q q1=abc
bad nan_value 1 "'nan' is not a finite number" -- eval rowing_legs --qd q1=nan
bad not_assignment 1 "expected NAME=VALUE, got 'q1'" -- eval rowing_legs --q q1
bad twice 1 "'q1' is given twice" -- eval rowing_legs --q q1=1,q1=2
bad unknown_input 1 "unknown input 'T_hip'" -- eval rowing_legs --u T_hip=3
bad unknown_parameter 1 "unknown parameter 'L9'" -- eval rowing_legs --param L9=3
bad unknown_preset 1 "unknown preset 'recumbent'" -- eval rowing_legs --preset recumbent
bad loop_cannot_close 1 "the loop cannot close" -- eval four_bar --param l0=2.5
bad extra_argument 2 "unexpected argument 'four_bar'" -- eval rowing_legs four_bar

# The cyclists: presets combine, --degrees applies to angle parameters, and
# parameters the legs cannot work with are refused naming the parameter.
# param_value NAME PREFIX -- ARGS...: eval's parameter NAME (SI) starts with PREFIX.
param_value() {
  local label=$1 name=$2 prefix=$3; shift 4
  if "$biodyn" "$@" | "$py" -c "
import json, sys
p = {x['name']: x['value'] for x in json.load(sys.stdin)['parameters']}
assert repr(p['$name']).startswith('$prefix'), p['$name']"; then passed=$((passed + 1)); else fail "$label"; fi
}
param_value presets_combine gamma2 4.18879 -- eval bicycle_3dof --preset recumbent,seed_compatible --json
param_value degrees_param xi 0.349065 -- eval bicycle_1dof --param xi=20 --degrees --json
bad raised_seat_1dof 1 "invalid parameters (d = 0.8 m): the legs cannot reach the pedals" -- eval bicycle_1dof --param d=0.8
bad seat_negative 1 "the seat distance d must be positive" -- eval bicycle_3dof --param d=-0.1
bad ankle_range 1 "the ankle range needs gamma1 < gamma2" -- eval bicycle_3dof --param gamma1=2,gamma2=1
bad unknown_study 1 "unknown study 'tabel'" -- study tabel
bad unknown_study_option 1 "unknown option 'angle'" -- study picture --out "$tmp/study" --set angle=3
bad study_option_with_unit 1 "study g_rank option 'max_evals' is not an angle: give a plain number" -- study g_rank --out "$tmp/study" --set max_evals=3deg

# Simulation: the crank coasting through a revolution on a flywheel.
ok simulate_revolution '"event": "theta4"' -- simulate bicycle_1dof --param J_f=0.5 --qd theta4=8 \
  --until theta4=7.853981633974483 --rtol 1e-10 --out "$tmp/sim.csv" --json
if [ -s "$tmp/sim.csv" ] && head -1 "$tmp/sim.csv" | grep -q '^t \[s\],theta4 \[rad\],theta1_l \[rad\]'; then passed=$((passed + 1)); else fail "simulate csv"; fi
bad simulate_tolerance 1 "tolerances must be positive" -- simulate four_bar --t-end 1 --rtol 0 --out "$tmp/x.csv"
bad simulate_input 1 "unknown input 'torque'" -- simulate four_bar --t-end 1 --u torque=1 --out "$tmp/x.csv"
bad simulate_loop 1 "the loop cannot close" -- simulate four_bar --t-end 1 --param l0=2.5 --out "$tmp/x.csv"
bad simulate_no_end 2 "give --t-end T (s) or --until NAME=VALUE" -- simulate four_bar --out "$tmp/x.csv"
# The Runge-Kutta integrator: the same revolution (Adams: 0.78930021050 s) to 1e-8 s; a bad name refused.
ok simulate_runge_kutta '"t_end": 0.78930020' -- simulate bicycle_1dof --param J_f=0.5 --qd theta4=8 \
  --until theta4=7.853981633974483 --rtol 1e-10 --integrator runge-kutta --out "$tmp/rk.csv" --json
bad simulate_integrator 1 "unknown integrator 'rk4' (expected adams or runge-kutta)" -- simulate four_bar --t-end 1 --integrator rk4 --out "$tmp/x.csv"
bad simulate_event_name 1 "unknown coordinate or output 'crank' of model four_bar (did you mean crank_power?)" -- simulate four_bar --until crank=1 --out "$tmp/x.csv"

# Simulation from an input-schedule file: the seed's analytic switch rule for
# one revolution from rest. The CSV holds what the schedule says at every row,
# the loops closed and the energy balance.
ok simulate_schedule '"event": "theta4"' -- simulate bicycle_1dof --inputs "$src/examples/inputs/cyclist_bang_bang.yaml" \
  --q theta4=0 --until theta4=360 --degrees --rtol 1e-10 --atol 1e-12 --out "$tmp/bang.csv" \
  --animation "$tmp/bang.gif" --json
if "$py" - "$tmp/bang.csv" "$tmp/out" <<'PY'
import csv, json, math, sys
# Header cells are "name [unit]" (docs/outputs.md); read by name.
rows = [{k.rsplit(" [", 1)[0]: v for k, v in r.items()} for r in csv.DictReader(open(sys.argv[1]))]
summary = json.load(open(sys.argv[2]))
assert len(rows) > 20, len(rows)
t = [float(r["t"]) for r in rows]
assert all(b > a for a, b in zip(t, t[1:])), "time must increase"
assert abs(t[-1] - summary["t_end"]) < 1e-12 and abs(t[-1] - 0.2675) < 5e-4, t[-1]
e0 = float(rows[0]["total"])
def window(angle, lo, hi):  # the schedule's +20 window [lo, hi) in degrees, periodic
    a = math.degrees(angle) % 360
    return 20.0 if lo <= a < hi else -20.0
for r in rows:
    th = float(r["theta4"])
    assert float(r["constraint_residual"]) < 1e-12, r["constraint_residual"]
    assert abs(float(r["total"]) - float(r["kinetic"]) - float(r["potential"])) < 1e-9
    assert abs(float(r["total"]) - e0 - float(r["work"])) < 1e-8 * max(1.0, abs(float(r["work"]))), r["t"]
    expected = {"u_kl": window(th, 85, 265), "u_kr": -window(th, 85, 265), "u_hl": window(th, 123.23, 299.05)}
    for name, value in expected.items():
        # at a switch the row may sit exactly on the break: skip rows within 1e-6 rad of one
        near = any(abs((math.degrees(th) - b + 180) % 360 - 180) < 1e-4 for b in (85, 265, 123.23, 299.05))
        assert near or float(r[name]) == value, (r["t"], name, r[name], value)
    knee = float(r["knee_l"])
    th1, th2 = float(r["theta1_l"]), float(r["theta2_l"])
    assert abs(knee - (th1 + math.pi - th2)) < 1e-12
PY
then passed=$((passed + 1)); else fail "simulate schedule csv contents"; fi
if [ "$(head -c 6 "$tmp/bang.gif" 2>/dev/null)" = "GIF89a" ] && [ -s "$tmp/bang.png" ]; then passed=$((passed + 1)); else fail "simulate: no GIF animation or PNG plot"; fi

# A run that fails midway (the four-bar reaches a toggle): one line naming the
# time and state, and the CSV up to then is complete (in NAME.partial.csv).
bad simulate_midway 1 "the integration failed at t = " -- simulate four_bar --param l1=0.55 --u tau=-20 --t-end 2 \
  --out "$tmp/mid.csv"
if "$py" - "$tmp/mid.partial.csv" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
assert len(rows) > 2 and all(len(r) == len(rows[0]) for r in rows), "incomplete rows"
[float(x) for r in rows[1:] for x in r]
PY
then passed=$((passed + 1)); else fail "simulate midway: CSV incomplete"; fi

# Bad schedule files: one line FILE:LINE:COL naming the culprit.
schedule() { printf '%s\n' "$@" >"$tmp/s.yaml"; }
schedule "inputs:" "  u_hx: 5"
bad schedule_input 1 "s.yaml:2:3: error: bicycle_1dof has no input 'u_hx' (did you mean u_hl or u_hr?)" -- \
  simulate bicycle_1dof --inputs "$tmp/s.yaml" --t-end 0.1 --out "$tmp/x.csv"
schedule "degrees: true" "inputs:" "  u_hl: {table: steps, variable: theta4, period: 360, breaks: [0, 200, 120], values: [1, 2, 3]}"
bad schedule_order 1 "s.yaml:3:63: error: u_hl: breakpoints must increase, but 2.094395 follows 3.490659" -- \
  simulate bicycle_1dof --inputs "$tmp/s.yaml" --t-end 0.1 --out "$tmp/x.csv"
schedule "inputs:" "  u_hl: {table: cubic, breaks: [0, 1], values: [1, 2]}"
bad schedule_shape 1 "s.yaml:2:17: error: u_hl: table must be steps, linear or spline, not 'cubic'" -- \
  simulate bicycle_1dof --inputs "$tmp/s.yaml" --t-end 0.1 --out "$tmp/x.csv"
schedule "inputs:" "  u_hl: {pd: theta9, kp: 1}"
bad schedule_coordinate 1 "s.yaml:2:14: error: u_hl: pd: bicycle_1dof has no coordinate 'theta9'" -- \
  simulate bicycle_1dof --inputs "$tmp/s.yaml" --t-end 0.1 --out "$tmp/x.csv"
schedule "inputs:" "  u_hl: {table: linear, breaks: [0, 1], values: [1]}"
bad schedule_values 1 "u_hl: needs as many values as breakpoints (2 breakpoints, 1 values)" -- \
  simulate bicycle_1dof --inputs "$tmp/s.yaml" --t-end 0.1 --out "$tmp/x.csv"
schedule "inputs:" "  u_hl: {table: linear, breaks: [0, 1], value: [1, 2]}"
bad schedule_key 1 "s.yaml:2:41: error: unknown key 'value' in u_hl" -- \
  simulate bicycle_1dof --inputs "$tmp/s.yaml" --t-end 0.1 --out "$tmp/x.csv"
schedule "inputs:" "  u_hl: [1, 2"
bad schedule_yaml 1 "s.yaml:2:9: error: malformed YAML: this bracket is never closed" -- simulate bicycle_1dof --inputs "$tmp/s.yaml" --t-end 0.1 --out "$tmp/x.csv"
bad schedule_and_u 2 "give either --u or --inputs" -- simulate bicycle_1dof --inputs "$tmp/s.yaml" --u u_hl=1 \
  --t-end 0.1 --out "$tmp/x.csv"
bad schedule_missing 1 "nothere.yaml:1:1: error: cannot read the input-schedule file: no such file" -- simulate bicycle_1dof \
  --inputs "$tmp/nothere.yaml" --t-end 0.1 --out "$tmp/x.csv"

# biodyn optimize: a double integrator (pendulum_chain_1 without gravity,
# pin inertia 1) in minimum time, then bad problem files.
source "$(dirname "$0")/double_integrator.sh"  # di FILE EXTRA-YAML...
di "$tmp/di.yaml"
if "$biodyn" optimize "$tmp/di.yaml" --out "$tmp/di" --json >"$tmp/di.json" 2>"$tmp/di.err" &&
   grep -q '^iter    0  objective' "$tmp/di.err" && [ -s "$tmp/di.csv" ] && [ -s "$tmp/di.sto" ] &&
   grep -q '^endheader' "$tmp/di.sto" && "$py" - "$tmp/di.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
for k in ["status", "objective", "final_time", "iterations", "solve_time", "max_state_error", "files", "units"]:
    assert k in d, k
assert d["converged"] and d["status"] == "Solve_Succeeded"
assert abs(d["final_time"] - 2.0) < 1e-2, d["final_time"]  # T = 2 sqrt(d); 20 trapezoidal intervals
assert d["max_state_error"] < 1e-2, d["max_state_error"]
PY
then passed=$((passed + 1)); else fail "optimize double integrator: $(head -c 300 "$tmp/di.err")"; fi
# An earlier solution as the guess: the same optimum in fewer iterations.
if "$biodyn" optimize "$tmp/di.yaml" --out "$tmp/di2" --guess "$tmp/di.csv" --json >"$tmp/di2.json" 2>/dev/null &&
   "$py" - "$tmp/di.json" "$tmp/di2.json" <<'PY'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
assert b["converged"] and abs(b["final_time"] - a["final_time"]) < 1e-6, (a["final_time"], b["final_time"])
assert b["iterations"] < a["iterations"], (a["iterations"], b["iterations"])
PY
then passed=$((passed + 1)); else fail "optimize warm start from an earlier solution"; fi
# Ipopt stopped early: plain message, exit 1, the last iterate written (as
# PREFIX.partial.*, not replacing a complete result) and marked.
di "$tmp/stop.yaml" "solver: {max_iterations: 2}"
"$biodyn" optimize "$tmp/stop.yaml" --out "$tmp/stop" --progress no >"$tmp/out" 2>"$tmp/err"
if [ $? -eq 1 ] && grep -q "Ipopt did not converge (Maximum_Iterations_Exceeded" "$tmp/err" &&
   grep -q "the last iterate is in $tmp/stop.partial.csv" "$tmp/err" && [ -s "$tmp/stop.partial.csv" ] &&
   [ ! -e "$tmp/stop.csv" ] && grep -q '"converged": false' "$tmp/stop.partial.json" &&
   grep -q '^converged=no' "$tmp/stop.partial.sto"; then
  passed=$((passed + 1))
else
  fail "optimize not converged: $(cat "$tmp/err")"
fi
sed 's/pendulum_chain_1/pendulum_chain_7/' "$tmp/di.yaml" > "$tmp/b1.yaml"
bad optimize_model 1 "b1.yaml:1:8: error: unknown model 'pendulum_chain_7'" -- optimize "$tmp/b1.yaml" --out "$tmp/o"
di "$tmp/b2.yaml"; sed -i "s/final: {q1: 1/final: {q9: 1/" "$tmp/b2.yaml"
bad optimize_coordinate 1 "b2.yaml:7:9: error: unknown coordinate or input 'q9' of model pendulum_chain_1" -- optimize "$tmp/b2.yaml" --out "$tmp/o"
di "$tmp/b3.yaml" "path: {tip_z: [null, 1]}"
bad optimize_output 1 "b3.yaml:9:8: error: unknown output 'tip_z' of model pendulum_chain_1 (did you mean tip_x or tip_y?)" -- optimize "$tmp/b3.yaml" --out "$tmp/o"
di "$tmp/b4.yaml"; sed -i "s/u1: \[-1, 1\]/u1: [1, -1]/" "$tmp/b4.yaml"
bad optimize_bounds 1 "b4.yaml:5:14: error: bounds of u1: the lower bound 1.000000 is above the upper bound -1.000000" -- optimize "$tmp/b4.yaml" --out "$tmp/o"
di "$tmp/b5.yaml" "periodic: {q1: 0.5}"
bad optimize_periodic 1 "b5.yaml:9:12: error: periodic q1 is infeasible: initial 0.000000 and final 1.000000 differ by 1.000000, not by the offset 0.500000" -- optimize "$tmp/b5.yaml" --out "$tmp/o"
printf 't,x,y\n0,1,2\n1,3,4\n' > "$tmp/guess.csv"
di "$tmp/b6.yaml" "guess: {file: $tmp/guess.csv}"
bad optimize_guess_columns 1 "guess.csv:1:1: error: no column of the guess file names a coordinate (NAME), an independent rate (NAME_d) or an input of model pendulum_chain_1" -- optimize "$tmp/b6.yaml" --out "$tmp/o"
printf 't,q1,q1_d\n0,0,0\n1,0.5\n' > "$tmp/guess2.csv"
di "$tmp/b7.yaml" "guess: {file: $tmp/guess2.csv}"
bad optimize_guess_row 1 "guess2.csv:3:1: error: 2 values, expected 3 (one per column)" -- optimize "$tmp/b7.yaml" --out "$tmp/o"
# Header cells with units (biodyn's own CSV files): the unit must be the column's SI unit.
printf 't [s],q1 [deg]\n0,0\n1,30\n' > "$tmp/guess3.csv"
di "$tmp/b8.yaml" "guess: {file: $tmp/guess3.csv}"
bad optimize_guess_unit 1 "guess3.csv:1:7: error: column 'q1 [deg]': expected the unit rad, got deg" -- optimize "$tmp/b8.yaml" --out "$tmp/o"
di "$tmp/b8.yaml" "colour: red"
bad optimize_key 1 "b8.yaml:9:1: error: unknown key 'colour' in the problem" -- optimize "$tmp/b8.yaml" --out "$tmp/o"
bad optimize_no_file 1 "nothing.yaml:1:1: error: cannot read the problem file: no such file" -- optimize "$tmp/nothing.yaml"
bad optimize_usage 2 "no problem file given" -- optimize

# A study writes its summary, and the picture a PNG.
if "$biodyn" study picture --out "$tmp/study" --model bicycle_1dof --set theta4=200 >/dev/null 2>&1 &&
   [ -s "$tmp/study/picture.json" ] && [ -s "$tmp/study/picture_bicycle_1dof.png" ]; then
  passed=$((passed + 1))
else
  fail "study picture: no summary or PNG"
fi

# An angle option (degrees) takes deg and pi too: pi/2 is the same picture as 90.
if "$biodyn" study picture --out "$tmp/deg_a" --set theta4=90 >/dev/null 2>&1 &&
   "$biodyn" study picture --out "$tmp/deg_b" --set theta4=pi/2 >/dev/null 2>&1 &&
   python3 - "$tmp/deg_a/picture.json" "$tmp/deg_b/picture.json" <<'PY'; then
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
drop = lambda j: {k: v for k, v in j.items() if k not in ("files", "settings")}
sys.exit(0 if drop(a) == drop(b) and "theta4 = 90 deg" in a["summary"][0] else 1)
PY
  passed=$((passed + 1))
else
  fail "study picture --set theta4=pi/2: not the picture of theta4=90"
fi

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
