#!/usr/bin/env bash
# Every problem file in models/problems/ solved by `biodyn optimize` at its
# default mesh and guess, with the figures of docs/results.md ("Optimal
# control") checked against independent references where one exists:
#   (a) minimum-time revolution: no slower than the analytic switch rule of
#       seed 001 (examples/inputs/cyclist_bang_bang.yaml) simulated by
#       `biodyn simulate` from the optimum's start, and close to it; the
#       re-simulation error falls as the trapezoidal rule's order says (about
#       4 times when the intervals double: 50, 100, 200);
#   (b) rowing stroke: periodic, the knee within its bound;
#   (c), (d) least effort with free ankles: below the effort of the best fixed
#       ankle of feedback_linearization (b), a feasible point of the same
#       problem; trapezoidal and Hermite-Simpson agree.
# Every figure of that section is checked to the digits printed there
# (objectives, iterations, re-simulation errors, switch angles, peak torques).
# About 20 s CPU.
#   check_flagships.sh BIODYN SOURCE_DIR
set -uo pipefail
biodyn=$1
src=$2
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failed=0
fail() { echo "FAIL: $*"; failed=$((failed + 1)); }

# optimize NAME FILE [ARGS...]: solves into $tmp/NAME.{json,csv}; must exit 0.
optimize() {
  local name=$1 file=$2; shift 2
  if ! "$biodyn" optimize "$file" --out "$tmp/$name" --progress no --json "$@" >"$tmp/$name.out" 2>"$tmp/$name.err"; then
    fail "$name: biodyn optimize $file $* exited non-zero: $(tail -c 300 "$tmp/$name.err")"
    return 1
  fi
}

# optimize_resimulation_fails NAME FILE [ARGS...]: as optimize, but the solve
# converges and the open-loop re-simulation of its inputs fails, so the
# command must exit 1, say so in one line and name the failure in the JSON.
optimize_resimulation_fails() {
  local name=$1 file=$2; shift 2
  "$biodyn" optimize "$file" --out "$tmp/$name" --progress no --json "$@" >"$tmp/$name.out" 2>"$tmp/$name.err"
  local rc=$?
  if [ $rc -ne 1 ] || ! grep -q "re-simulation" "$tmp/$name.err" || [ "$(wc -l <"$tmp/$name.err")" -ne 1 ]; then
    fail "$name: expected exit 1 and one line naming the failed re-simulation, got $rc: $(tail -c 300 "$tmp/$name.err")"
    return 1
  fi
}

# check NAME PYTHON: runs PYTHON with j = the JSON summary of NAME, tmp = $tmp.
check() {
  local name=$1 code=$2
  if "$py" - "$tmp" "$name" <<PY
import csv, json, math, sys
tmp, name = sys.argv[1], sys.argv[2]
j = json.load(open(f"{tmp}/{name}.json"))
# Header cells "name [unit]" (docs/outputs.md): read by name.
rows = [{k.rsplit(" [", 1)[0]: v for k, v in r.items()} for r in csv.DictReader(open(f"{tmp}/{name}.csv"))]
def near(value, expected, tolerance, what):
    assert abs(value - expected) <= tolerance, f"{what}: {value!r}, expected {expected} +- {tolerance}"
def peaks():  # the largest |u| of each input
    return {u: max(abs(float(r[u])) for r in rows) for u in rows[0] if u.startswith("u_")}
def largest(u, value):  # u has the largest torque of all, value to 0.05 N m
    p = peaks()
    near(p[u], value, 0.05, f"largest torque ({u})")
    assert max(p.values()) == p[u], p
assert j["converged"] is True, j["status"]
$code
PY
  then echo "ok: $name"; else fail "$name"; fi
}

p=$src/models/problems

# (a) bicycle_1dof minimum time: 100 intervals (the file's mesh), 50 and 200.
for n in 50 100 200; do optimize min_time_$n "$p/bicycle_1dof_min_time.yaml" --intervals $n; done
check min_time_100 '
near(j["final_time"], 0.25761559, 5e-9, "T at 100 intervals")
assert j["iterations"] == 38, j["iterations"]
near(math.degrees(float(rows[0]["theta4"])) % 360, 145.7, 0.05, "start angle")
near(j["max_state_error"], 0.24, 0.005, "re-simulation error at 100 intervals")
theta = [math.degrees(float(r["theta4"])) for r in rows]
switches = {"u_hl": (124.45, 300.38), "u_hr": (115.69, 300.38), "u_kl": (85.83, 264.71), "u_kr": (85.83, 264.71)}
for u, expected in switches.items():
    v = [float(r[u]) for r in rows]
    within = sum(abs(abs(x) - 20) < 0.05 for x in v)
    tight = sum(abs(abs(x) - 20) < 1e-3 for x in v)
    assert 99 <= within <= 101 and 86 <= tight <= 89, (u, within, tight)
    # the switches: zero crossings, linear between the points, crank angle mod 360
    cross = sorted((theta[i] + v[i] / (v[i] - v[i + 1]) * (theta[i + 1] - theta[i])) % 360
                   for i in range(len(v) - 1) if v[i] * v[i + 1] < 0)
    assert len(cross) == 2 and all(abs(c - e) < 0.05 for c, e in zip(cross, expected)), (u, cross)'
check min_time_50 'near(j["final_time"], 0.25759105, 5e-9, "T at 50 intervals")'
check min_time_200 'near(j["final_time"], 0.25761618, 5e-9, "T at 200 intervals")'
# Second order: the error at 50, 100, 200 intervals falls by 3 to 5.5 at each doubling.
if "$py" - "$tmp" <<'PY'
import json, sys
e = [json.load(open(f"{sys.argv[1]}/min_time_{n}.json"))["max_state_error"] for n in (50, 100, 200)]
print("re-simulation errors at 50, 100, 200 intervals:", e, "ratios", e[0] / e[1], e[1] / e[2])
assert all(3 < a / b < 5.5 for a, b in zip(e, e[1:])), e
PY
then echo "ok: min_time order"; else fail "min_time: re-simulation error against the trapezoidal rule's order"; fi

# The analytic switch rule from the optimum's start (rest), one revolution.
start=$("$py" -c "import csv, math; r = next(csv.DictReader(open('$tmp/min_time_100.csv'))); print(repr(math.degrees(float(r['theta4 [rad]']))))")
end=$("$py" -c "print(repr($start + 360))")
if "$biodyn" simulate bicycle_1dof --inputs "$src/examples/inputs/cyclist_bang_bang.yaml" --degrees \
    --q theta4="$start" --until theta4="$end" --rtol 1e-10 --atol 1e-12 --out "$tmp/rule.csv" --plot "$tmp/rule.png" \
    --json >"$tmp/rule.json" 2>"$tmp/rule.err"; then
  if "$py" - "$tmp" <<'PY'
import json, sys
rule = json.load(open(f"{sys.argv[1]}/rule.json"))["t_end"]
opt = [json.load(open(f"{sys.argv[1]}/min_time_{n}.json"))["final_time"] for n in (100, 200)]
print(f"analytic switch rule from the optimum's start: {rule:.9f} s; collocation (100, 200 intervals): {opt}")
assert all(t <= rule for t in opt), (opt, rule)
assert rule - opt[1] < 2e-6, (opt, rule)  # measured 4.9e-7 s
PY
  then echo "ok: min_time against the switch rule"; else fail "min_time against the analytic switch rule"; fi
else
  fail "simulate the switch rule: $(tail -c 300 "$tmp/rule.err")"
fi

# (b) rowing_legs periodic stroke, Hermite-Simpson, 100 intervals.
optimize rowing "$p/rowing_legs_stroke.yaml"
check rowing '
near(j["objective"], 0.0966483, 5e-8, "objective")
assert j["iterations"] == 10, j["iterations"]
near(j["max_coordinate_error"], 0.02, 0.005, "re-simulated coordinate error")
near(j["max_rate_error"], 0.076, 0.005, "re-simulated rate error")
knee = [math.degrees(float(r["knee_angle"])) for r in rows]
assert max(knee) <= 164 + 1e-6, max(knee)
near(min(knee), 51.7, 0.05, "smallest knee angle"); near(max(knee), 163.6, 0.05, "largest knee angle")
near(max(float(r["T_knee"]) for r in rows), 318, 0.5, "the extension impulse at the catch")
near(float(rows[-1]["q1"]), float(rows[0]["q1"]), 1e-8, "q1 periodic")
near(float(rows[-1]["q1_d"]), float(rows[0]["q1_d"]), 1e-8, "q1 rate periodic")'

# (c) bicycle_3dof least effort, upright: trapezoidal (the file) and Hermite-Simpson.
optimize effort "$p/bicycle_3dof_min_effort.yaml"
check effort '
near(j["objective"], 23.460, 5e-4, "objective")
assert j["iterations"] == 44, j["iterations"]
assert j["objective"] < 161.73, "not below the best fixed ankle in 70..140 deg"
near(j["max_coordinate_error"], 1.8, 0.05, "re-simulated coordinate error"); near(j["max_rate_error"], 16, 0.5, "rate error")
assert all(2 <= p <= 4 for p in peaks().values()), peaks()
largest("u_hl", 3.9)
for side in ("l", "r"):
    phi = [math.degrees(float(r["phi_" + side])) for r in rows]
    assert 70 - 1e-5 <= min(phi) and max(phi) <= 140 + 1e-5, (side, min(phi), max(phi))'
sed 's/transcription: trapezoidal/transcription: hermite-simpson/' "$p/bicycle_3dof_min_effort.yaml" >"$tmp/effort_hs.yaml"
optimize effort_hs "$tmp/effort_hs.yaml"
check effort_hs '
near(j["objective"], 23.510, 5e-4, "objective")
trap = json.load(open(f"{tmp}/effort.json"))["objective"]
assert abs(j["objective"] - trap) < 0.0025 * trap, (j["objective"], trap)
near(j["max_coordinate_error"], 0.11, 0.005, "re-simulated coordinate error"); near(j["max_rate_error"], 0.67, 0.005, "rate error")'

# (d) recumbent and raised seats.
optimize recumbent "$p/bicycle_3dof_min_effort_recumbent.yaml"
check recumbent '
near(j["objective"], 43.50, 5e-3, "objective")
assert j["iterations"] == 38, j["iterations"]
assert j["objective"] < 255.28, "not below the best fixed ankle in 70..140 deg"
largest("u_al", 9.6)'
# The raised seat's optima are found, but their torques re-simulated open
# loop do not close the left loop (at t = 1.03 s from the default optimum;
# docs/results.md (d)).
optimize_resimulation_fails raised "$p/bicycle_3dof_min_effort_raised.yaml"
check raised '
assert "resimulation_failure" in j and "max_state_error" not in j, j.get("resimulation_failure")
near(j["objective"], 33.20, 5e-3, "objective")
assert j["iterations"] == 371, j["iterations"]  # 464 before the forward-over-reverse Hessians (same optimum)
assert j["objective"] < 112.92, "not below the best fixed ankle in 70..140 deg"
largest("u_al", 7.4)'
# With the adaptive barrier update the raised problem ends in another local
# minimum (34.744; with the Hessians forward over forward it was 33.87 after
# 315 iterations, and its re-simulation failed: this problem's path through
# Ipopt depends on the Hessian's rounding, docs/results.md (d)).
{ cat "$p/bicycle_3dof_min_effort_raised.yaml"; echo "solver: {mu_strategy: adaptive}"; } >"$tmp/raised_adaptive.yaml"
optimize raised_adaptive "$tmp/raised_adaptive.yaml"
check raised_adaptive '
near(j["objective"], 34.744, 5e-3, "objective")
assert j["objective"] > 33.20, "not the optimum of the default strategy"
assert j["iterations"] == 457, j["iterations"]'

[ "$failed" -eq 0 ] || { echo "$failed flagship checks failed"; exit 1; }
echo "all flagship checks passed"
