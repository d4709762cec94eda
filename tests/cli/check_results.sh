#!/usr/bin/env bash
# Honest results (issue 10 item 4, issue 11 item 4): `biodyn optimize
# --repeat` works and gives the figures docs/results.md quotes; the text line
# and the JSON carry the same figures; a run stopped by Ipopt's iteration
# limit, and one whose plot fails, exit 1 and say so in one line; an NLopt
# search stopped by its evaluation limit is reported as such by the study.
#
#   check_results.sh BIODYN
set -uo pipefail
biodyn=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
src=$(cd "$(dirname "$0")/../.." && pwd)
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0 failed=0
fail() { echo "FAIL: $*"; failed=$((failed + 1)); }
pass() { passed=$((passed + 1)); }

# ----- --repeat on the periodic stroke (docs/results.md, "(b) rowing_legs") ----------
"$biodyn" optimize "$src/models/problems/rowing_legs_stroke.yaml" --repeat 10 --out "$tmp/stroke" --progress no \
  >"$tmp/stroke.txt" 2>"$tmp/stroke.err"
rc=$?
if [ $rc -eq 0 ] && [ ! -s "$tmp/stroke.err" ] && "$py" - "$tmp/stroke.json" "$tmp/stroke.txt" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
text = open(sys.argv[2]).read()
assert d["converged"] and d["status"] == "Solve_Succeeded" and d["iterations"] == 10, (d["status"], d["iterations"])
for k in ("repeat_open_loop_failure", "repeat_feedback_failure", "resimulation_failure", "plot_failure"):
    assert k not in d, (k, d.get(k))
open_loop, feedback = d["repeat_open_loop_drift"], d["repeat_feedback_drift"]
assert d["repeat_cycles"] == 10 and len(open_loop) == 10 and len(feedback) == 10, (len(open_loop), len(feedback))
# "the drift grows by a factor of about 5 per stroke: 0.03, 0.39, 10.5 rad ..."
for got, quoted in zip(open_loop, (0.03, 0.39, 10.5)):
    assert abs(got - quoted) <= 0.05 * quoted + 0.005, (got, quoted)
assert all(b > a for a, b in zip(open_loop, open_loop[1:])), open_loop
# "every stroke ends within 0.0036 of the start, the same at stroke 1 and stroke 10"
assert max(feedback) < 0.0036 and max(feedback) - min(feedback) < 1e-6 * max(feedback) + 1e-9, feedback
# "at most 9.8 N m against the 318 N m of the optimum"
assert d["repeat_feedback_largest_correction"] <= 9.8, d["repeat_feedback_largest_correction"]
assert round(d["largest_optimal_input"]) == 318, d["largest_optimal_input"]
# "Re-simulating one stroke gives 0.02 rad and 0.08 rad/s"
assert d["max_coordinate_error"] <= 0.02 and d["max_rate_error"] <= 0.08, (d["max_coordinate_error"], d["max_rate_error"])
# The text line carries the JSON's figures.
for figure in ("re-simulated state error %.3g" % d["max_state_error"],
               "open-loop drift %.3g after cycle 10" % open_loop[-1],
               "with feedback %.3g after cycle 10" % feedback[-1],
               "largest correction %.3g" % d["repeat_feedback_largest_correction"],
               "objective %.9g" % d["objective"], "%d iterations" % d["iterations"]):
    assert figure in text, (figure, text)
PY
then pass; else fail "optimize --repeat 10 (exit $rc): $(head -c 400 "$tmp/stroke.err")"; fi
# --json: the summary alone on stdout, and the same figures as the file.
if "$biodyn" optimize "$src/models/problems/rowing_legs_stroke.yaml" --repeat 2 --out "$tmp/stroke2" --json \
     >"$tmp/stroke2.out" 2>/dev/null &&
   "$py" - "$tmp/stroke2.out" "$tmp/stroke2.json" <<'PY'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
assert a == b and len(a["repeat_feedback_drift"]) == 2, (a.keys(),)
PY
then pass; else fail "optimize --repeat 2 --json"; fi

# ----- Ipopt stopped by its iteration limit: not converged, exit 1, one line ----------
sed 's/max_iterations: 200/max_iterations: 1/' "$src/tests/cli/bad_inputs/cases/valid_problem.yaml" >"$tmp/limit.yaml"
"$biodyn" optimize "$tmp/limit.yaml" --out "$tmp/limit" --progress no >"$tmp/limit.txt" 2>"$tmp/limit.err"
rc=$?
if [ $rc -eq 1 ] && [ "$(wc -l <"$tmp/limit.err")" -eq 1 ] && [ ! -s "$tmp/limit.txt" ] &&
   grep -q "^biodyn: error: Ipopt did not converge (Maximum_Iterations_Exceeded after 1 iterations: stopped at its iteration limit, max_iterations 1)" "$tmp/limit.err" &&
   [ ! -e "$tmp/limit.json" ] && "$py" - "$tmp/limit.partial.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["status"] == "Maximum_Iterations_Exceeded" and d["converged"] is False and d["iterations"] == 1, d
PY
then pass; else fail "max_iterations 1 (exit $rc): $(cat "$tmp/limit.err")"; fi

# ----- a failed plot is a failed result: exit 1, said in the text and the JSON --------
PATH=/nonexistent "$biodyn" optimize "$src/tests/cli/bad_inputs/cases/valid_problem.yaml" --out "$tmp/noplot" \
  --progress no >"$tmp/noplot.txt" 2>"$tmp/noplot.err"
rc=$?
if [ $rc -eq 1 ] && [ "$(wc -l <"$tmp/noplot.err")" -eq 1 ] && grep -q "^biodyn: error: the plot failed: " "$tmp/noplot.err" &&
   grep -q "wrote $tmp/noplot.{csv,sto,json}$" "$tmp/noplot.txt" && [ ! -e "$tmp/noplot.png" ] &&
   grep -q '"plot_failure"' "$tmp/noplot.json" && ! grep -q '"plot":' "$tmp/noplot.json"; then
  pass
else
  fail "optimize without gnuplot (exit $rc): $(cat "$tmp/noplot.err") / $(cat "$tmp/noplot.txt")"
fi

# ----- NLopt: an evaluation limit is reported, not taken for convergence --------------
if "$biodyn" study g_rank --set max_evals=10,theta4_starts=1,theta3_starts=2,range_starts=1,map_step=30 \
     --out "$tmp/g_rank" --json >"$tmp/g_rank.json" 2>"$tmp/g_rank.err" &&
   "$py" - "$tmp/g_rank.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
for name, seat in d["seats"].items():
    status = seat["search_status"]
    assert status.get("MAXEVAL_REACHED", 0) == seat["local_searches"] > 0, (name, status, seat["local_searches"])
PY
then pass; else fail "g_rank max_evals=10: search_status $(head -c 300 "$tmp/g_rank.err")"; fi

echo "check_results: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
