#!/usr/bin/env bash
# Solve time and Ipopt iterations of the flagship optimal-control problems
# (issue 5 (a) to (c)) at 50, 100 and 200 intervals, and the swing-up of
# pendulum_chain_20 (issue 14, 80 variables per point) on its own mesh of 40
# intervals. Not part of ctest.
# Prints a table and writes it, with the machine and its load, to
# results/bench/tables/optimize.md (bench/update_docs.py puts it into
# docs/performance.md).
#   bash bench/optimize_bench.sh [build/cli/biodyn]
set -euo pipefail
cd "$(dirname "$0")/.."
biodyn=${1:-build/cli/biodyn}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
load_start=$(cut -d' ' -f1 /proc/loadavg)
for problem in bicycle_1dof_min_time rowing_legs_stroke bicycle_3dof_min_effort; do
  for n in 50 100 200; do
    "$biodyn" optimize "models/problems/$problem.yaml" --intervals "$n" --out "$out/$problem" --progress no --json \
      > "$out/${problem}_$n.json" || true
  done
done
"$biodyn" optimize models/problems/pendulum_chain_20_swing_up.yaml --out "$out/swing_up" --progress no --json \
  > "$out/pendulum_chain_20_swing_up_40.json" || true
mkdir -p results/bench/tables
/usr/bin/python3 - "$out" "$load_start" <<'PY'
import json, sys
sys.path.insert(0, "bench")
from update_docs import load_average, machine_line
out, load_start = sys.argv[1], sys.argv[2]
labels = {"bicycle_1dof_min_time": "(a) bicycle_1dof minimum time, trapezoidal",
          "rowing_legs_stroke": "(b) rowing_legs periodic stroke, Hermite-Simpson",
          "bicycle_3dof_min_effort": "(c) bicycle_3dof minimum effort, trapezoidal",
          "pendulum_chain_20_swing_up": "pendulum_chain_20 swing-up, trapezoidal"}
meshes = {"pendulum_chain_20_swing_up": (40,)}
units = {"bicycle_1dof_min_time": " s"}
lines = [machine_line(load_start, load_average()), "",
         "| problem | intervals | iterations | wall (s) | CPU (s) | objective | re-simulated state error |",
         "|---|---|---|---|---|---|---|"]
for problem, label in labels.items():
    for i, n in enumerate(meshes.get(problem, (50, 100, 200))):
        d = json.load(open(f"{out}/{problem}_{n}.json"))
        note = "" if d["converged"] else f" (NOT CONVERGED: {d['status']})"
        lines.append(f"| {label if i == 0 else ''} | {n} | {d['iterations']} | {d['solve_time']:.3f} | "
                     f"{d['solve_cpu_time']:.3f} | {d['objective']:.9g}{units.get(problem, '')}{note} | "
                     f"{d['max_state_error']:.2g} |")
table = "\n".join(lines) + "\n"
print(table)
open("results/bench/tables/optimize.md", "w").write(table)
PY
