#!/usr/bin/env bash
# Figures of docs/results.md (seed 000) that come from `biodyn eval` and the
# demo (scripts/demo.sh: examples/rowing_sweep), checked to the digits printed
# there: Table I's catch configuration, the reduced mass matrix M at the
# catch, at q1 = 37 deg and at the finish, and the demo's table.
#   check_figures.sh BIODYN ROWING_SWEEP
set -uo pipefail
biodyn=$1
sweep=$2
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

"$sweep" "$tmp" >"$tmp/sweep.out" 2>&1 || { echo "FAIL: rowing_sweep: $(tail -c 300 "$tmp/sweep.out")"; exit 1; }
finish=$("$py" -c "import csv, math; r = list(csv.DictReader(open('$tmp/rowing_sweep.csv'))); print(repr(math.degrees(float(r[-1]['q1 [rad]']))))")
for q in 66.6 37 "$finish"; do
  "$biodyn" eval rowing_legs --q q1="$q" --degrees --json >"$tmp/eval_$q.json" || { echo "FAIL: eval q1=$q"; exit 1; }
done
"$py" - "$tmp" "$finish" <<'PY' || exit 1
import csv, json, math, sys
tmp, finish = sys.argv[1], sys.argv[2]
def near(value, expected, tolerance, what):
    assert abs(value - expected) <= tolerance, f"{what}: {value!r}, expected {expected} +- {tolerance}"
    print(f"ok: {what} = {value:.6g}")
catch = json.load(open(f"{tmp}/eval_66.6.json"))
near(math.degrees(catch["q"][1]), 26.5703, 5e-5, "Table I: q2 [deg]")
near(catch["q"][2], 0.360431, 5e-7, "Table I: q3 [m]")
outputs = {o["name"]: o["value"] for o in catch["outputs"]}
near(math.degrees(outputs["knee_angle"]), 49.97, 0.005, "Table I: knee [deg]")
near(catch["reduced_mass_matrix"][0][0], 32.5, 0.05, "M at the catch [kg m^2]")
near(json.load(open(f"{tmp}/eval_37.json"))["reduced_mass_matrix"][0][0], 16.1, 0.05, "M at q1 = 37 deg")
near(json.load(open(f"{tmp}/eval_{finish}.json"))["reduced_mass_matrix"][0][0], 2.08, 0.005, "M at the finish")
# Header cells "name [unit]" (docs/outputs.md), SI values.
header = next(csv.reader(open(f"{tmp}/rowing_sweep.csv")))
for cell in ("t [s]", "q1 [rad]", "q3 [m]", "knee_angle [rad]", "T_knee_constant_rate [N m]", "kinetic [J]",
             "potential [J]", "total [J]"):
    assert cell in header, (cell, header)
rows = {round(float(r["t [s]"]), 6): {k.rsplit(" [", 1)[0]: v for k, v in r.items()}
        for r in csv.DictReader(open(f"{tmp}/rowing_sweep.csv"))}
# docs/results.md, "The demo": t, q1 [deg], q3 [m], knee [deg], T_knee, kinetic, potential, total
table = [(0.0, 66.6, 0.360, 50.0, -11.9, 16.96, 38.53, 55.50),
         (0.5, 37.4, 0.683, 106.4, -27.3, 8.51, 25.47, 33.99),
         (1.0, 8.1, 0.845, 164.0, -24.1, 1.08, 5.92, 7.00)]
for t, q1, q3, knee, torque, kinetic, potential, total in table:
    r = rows[t]
    near(math.degrees(float(r["q1"])), q1, 0.05, f"demo t = {t}: q1")
    near(float(r["q3"]), q3, 5e-4, f"demo t = {t}: q3")
    near(math.degrees(float(r["knee_angle"])), knee, 0.05, f"demo t = {t}: knee")
    near(float(r["T_knee_constant_rate"]), torque, 0.05, f"demo t = {t}: T_knee")
    near(float(r["kinetic"]), kinetic, 0.005, f"demo t = {t}: kinetic")
    near(float(r["potential"]), potential, 0.005, f"demo t = {t}: potential")
    near(float(r["total"]), total, 0.005, f"demo t = {t}: total")
near(math.degrees(float(rows[1.0]["q1"])), 8.10, 0.005, "finish q1 [deg]")
PY
echo "all figure checks passed"
