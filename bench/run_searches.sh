#!/usr/bin/env bash
# The searches users wait for (issue 14): `biodyn study learning` (default,
# 12 starts) and `biodyn study ankle_feedback_learning` (default, one start;
# and starts=12), each on one thread and on every core: wall and CPU
# seconds (user + system, of the study's process) and the threads used.
# Prints a table and writes it, with the machine and its load, to
# results/bench/tables/searches.md (bench/update_docs.py puts it into
# docs/performance.md). Not a test: nothing fails on time.
#
#   bash bench/run_searches.sh [build/cli/biodyn]
#
# Environment:
#   BIODYN_BENCH_BASE   another biodyn (such as an older build) timed beside
#                       it on the same runs, for before/after figures
#                       (without the option threads, which it may not know)
#   BIODYN_BENCH_QUICK  1: leave out ankle_feedback_learning starts=12
set -euo pipefail
cd "$(dirname "$0")/.."
biodyn=${1:-build/cli/biodyn}
[ -x "$biodyn" ] || { echo "run_searches: error: $biodyn not built (bash scripts/build.sh)" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
mkdir -p results/bench/tables
/usr/bin/python3 - "$biodyn" "${BIODYN_BENCH_BASE:-}" "${BIODYN_BENCH_QUICK:-0}" "$out" <<'PY'
import json, os, resource, subprocess, sys, time
sys.path.insert(0, "bench")
from update_docs import load_average, machine_line
biodyn, base, quick, out = sys.argv[1], sys.argv[2], sys.argv[3] == "1", sys.argv[4]
load_start = load_average()
runs = [("learning", "", "default (12 starts)"), ("ankle_feedback_learning", "", "default (1 start, 4 rows)")]
if not quick:
    runs.append(("ankle_feedback_learning", "starts=12", "starts=12 (4 rows)"))

def timed(program, study, settings):
    """Wall and CPU seconds of one run, and its summary."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.monotonic()
    folder = os.path.join(out, str(len(os.listdir(out))))
    command = [program, "study", study, "--out", folder] + (["--set", settings] if settings else [])
    done = subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if done.returncode != 0:
        sys.exit("run_searches: error: %s failed:\n%s" % (" ".join(command), done.stderr))
    wall = time.monotonic() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
    return wall, cpu, json.load(open(os.path.join(folder, study + ".json")))

def fastest(study, summary):
    if study == "learning":
        return "case 3 %.6f s" % summary["cases"]["case3"]["best"]["time"]
    return ", ".join("row %d %.6f s" % (r["row"], r["best_time"]) if "best_time" in r else "row %d none" % r["row"]
                     for r in summary["rows"])

lines = [machine_line(load_start, "LOAD_END"), "",
         "| study | run | build | threads | wall [s] | CPU [s] | fastest |", "|---|---|---|---|---|---|---|"]
for study, settings, label in runs:
    rows = []
    if base:
        wall, cpu, s = timed(base, study, settings)
        rows.append(("before (BIODYN_BENCH_BASE)", "1", wall, cpu, fastest(study, s)))
    for threads in ("1", "0"):
        joined = ",".join(x for x in (settings, "threads=" + threads) if x)
        wall, cpu, s = timed(biodyn, study, joined)
        rows.append(("this", str(s["threads"]), wall, cpu, fastest(study, s)))
    for i, (build, threads, wall, cpu, best) in enumerate(rows):
        lines.append("| %s | %s | %s | %s | %.2f | %.2f | %s |" %
                     (study if i == 0 else "", label if i == 0 else "", build, threads, wall, cpu, best))
        print(lines[-1], flush=True)
lines[0] = machine_line(load_start, load_average())
table = "\n".join(lines) + "\n"
print(table)
open("results/bench/tables/searches.md", "w").write(table)
PY
