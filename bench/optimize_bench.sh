#!/usr/bin/env bash
# Solve time and Ipopt iterations of the flagship optimal-control problems
# (issue 5 (a) to (c)) at 50, 100 and 200 intervals. Not part of ctest.
#   bash bench/optimize_bench.sh [build/cli/biodyn]
set -euo pipefail
cd "$(dirname "$0")/.."
biodyn=${1:-build/cli/biodyn}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
printf '%-32s %9s %10s %10s %10s %14s %12s\n' problem intervals iterations wall_s cpu_s objective state_error
for problem in bicycle_1dof_min_time rowing_legs_stroke bicycle_3dof_min_effort; do
  for n in 50 100 200; do
    "$biodyn" optimize "models/problems/$problem.yaml" --intervals "$n" --out "$out/$problem" --progress no --json \
      > "$out/summary.json" || true
    /usr/bin/python3 - "$problem" "$n" "$out/summary.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[3]))
print(f"{sys.argv[1]:<32} {sys.argv[2]:>9} {d['iterations']:>10} {d['solve_seconds']:>10.3f} {d['solve_cpu_seconds']:>10.3f} {d['objective']:>14.8g}"
      f" {d['max_state_error']:>12.3g}" + ("" if d["converged"] else "  NOT CONVERGED " + d["status"]))
PY
  done
done
