#!/usr/bin/env python3
"""Side by side, in one run: one revolution of bicycle_1dof (coasting on a
flywheel J_f = 0.5 kg m^2 from theta4 = 90 deg at 8 rad/s) at rtol 1e-8, by
biodyn (bench/simulate_bench on the generated kernels, with each integrator:
ARKODE's explicit Runge-Kutta and CVODE's Adams method) and by SciPy's
solve_ivp on a SymPy-lambdified right-hand side of the same model (the
independent derivation in tests/independent/spec_models.py: Newton on the
loops from the previous solution, then the reduced equations with NumPy).
Prints both times, the ratio and the revolution times, and exits non-zero
when the revolution times differ by more than 1e-7 s (docs/performance.md
states the difference the default run gives).

    /usr/bin/python3 bench/simulate_vs_scipy.py [BUILD_DIR]
"""
import json
import math
import os
import subprocess
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests", "independent"))
import spec_models  # noqa: E402

build = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "..", "build")

# --- biodyn -------------------------------------------------------------------
load_start = open("/proc/loadavg").read().split()[0]
out = subprocess.run([os.path.join(build, "bench", "simulate_bench"),
                      "--benchmark_format=json", "--benchmark_repetitions=5",
                      "--benchmark_report_aggregates_only=true"], check=True, capture_output=True, text=True).stdout
runs = {b["name"]: b for b in json.loads(out)["benchmarks"]}
rk = runs["bm_bicycle_revolution/runge-kutta_median"]
adams = runs["bm_bicycle_revolution/adams_median"]
median = rk  # the faster integrator is compared with SciPy
biodyn_seconds = median["cpu_time"] * 1e-6
biodyn_t = median["t_revolution_s"]
drives = {name: runs[f"bm_rowing_drive/{name}_median"] for name in ("runge-kutta", "adams")}

# --- SciPy on the SymPy model -------------------------------------------------
model = spec_models.get_model("bicycle_1dof")
pvec = model.param_vector({"J_f": 0.5})
start = math.pi / 2
state = {"q": model.solve([start], pvec)}


def rhs(t, y):
    q = model.solve([y[0]], pvec, guess=state["q"])  # Newton from the previous solution
    state["q"] = q
    res = model.evaluate_at(q, [y[1]], np.zeros(4), pvec)
    return [y[1], res["qdd"][0]]


def revolution(t, y):
    return y[0] - (start + 2 * math.pi)


revolution.terminal = True
revolution.direction = 1

best = math.inf
for _ in range(3):
    state["q"] = model.solve([start], pvec)
    t0 = time.process_time()
    sol = solve_ivp(rhs, (0, 10), [start, 8.0], method="DOP853", rtol=1e-8, atol=1e-10, events=revolution)
    best = min(best, time.process_time() - t0)
scipy_t = float(sol.t_events[0][0])

print("one revolution of bicycle_1dof at rtol 1e-8 (CPU time)")
for name, run in (("ARKODE Runge-Kutta", rk), ("CVODE Adams", adams)):
    print(f"  biodyn ({name:18s}):    {run['cpu_time']:10.1f} us   revolution {run['t_revolution_s']:.12f} s "
          f"({run['steps']:.0f} steps, {run['rhs']:.0f} evaluations, {run['loop_solves']:.0f} loop solves)")
print(f"  SciPy solve_ivp on SymPy lambdify: {best * 1e6:10.1f} us   revolution {scipy_t:.9f} s "
      f"({sol.nfev} evaluations)")
print(f"  ratio: {best / biodyn_seconds:.0f} times faster; revolution times differ by {abs(scipy_t - biodyn_t):.2e} s")
diff = abs(scipy_t - biodyn_t)
print(f"  revolution times: biodyn {biodyn_t!r} s, SciPy {scipy_t!r} s")

# The table of docs/performance.md ("Simulation"), for bench/update_docs.py.
sys.path.insert(0, HERE)
from update_docs import load_average, machine_line  # noqa: E402
table = [machine_line(load_start, load_average()), "",
         "| problem | integrator | steps | right-hand sides | loop solves | ns per right-hand side | biodyn | "
         "SciPy + SymPy | ratio | event time (s) |",
         "|---|---|---|---|---|---|---|---|---|---|"]
for name, run in (("runge-kutta", rk), ("adams", adams)):
    table.append(f"| bicycle_1dof, one revolution coasting on a flywheel | {name} | {run['steps']:.0f} | {run['rhs']:.0f} | "
                 f"{run['loop_solves']:.0f} | {run['cpu_time'] * 1e3 / run['rhs']:.0f} | {run['cpu_time']:.0f} us | "
                 f"{best * 1e3:.0f} ms | {best / (run['cpu_time'] * 1e-6):.0f} | {run['t_revolution_s']:.10f} |")
for name, run in drives.items():
    table.append(f"| rowing_legs, one drive at 100 N m to a 164 deg knee | {name} | {run['steps']:.0f} | {run['rhs']:.0f} | "
                 f"{run['loop_solves']:.0f} | {run['cpu_time'] * 1e3 / run['rhs']:.0f} | {run['cpu_time']:.0f} us | - | - | "
                 f"{run['t_drive_s']:.10f} |")
table += ["", f"SciPy: {sol.nfev} right-hand sides, revolution {scipy_t:.10f} s; the revolution times (Runge-Kutta "
          f"against SciPy) differ by {diff:.1e} s (the script fails above 1e-7 s)."]
os.makedirs(os.path.join(HERE, "..", "results", "bench", "tables"), exist_ok=True)
open(os.path.join(HERE, "..", "results", "bench", "tables", "simulate.md"), "w").write("\n".join(table) + "\n")
if not diff <= 1e-7:
    sys.exit(f"simulate_vs_scipy: error: the revolution times differ by {diff:.3g} s (more than 1e-7 s)")
