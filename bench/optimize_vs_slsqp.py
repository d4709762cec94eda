#!/usr/bin/env python3
"""Side by side, in one run: flagship (a) (bicycle_1dof, the fastest
revolution from rest, |u| <= 20 N m, free start) on the same trapezoidal
transcription, solved by biodyn (`biodyn optimize`, Ipopt with the exact
sparse derivatives of the generated kernels) and by SciPy's SLSQP on the
SymPy-lambdified dynamics of the independent derivation
(tests/independent/spec_models.py: Newton on the loops, then the reduced
equations), with finite-difference constraint Jacobians computed node by
node. Prints both times (wall), iterations and optimal times.

    /usr/bin/python3 bench/optimize_vs_slsqp.py [BUILD_DIR] [INTERVALS]
"""
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.optimize import minimize

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests", "independent"))
import spec_models  # noqa: E402

build = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "..", "build")
N = int(sys.argv[2]) if len(sys.argv) > 2 else 20
problem = os.path.join(HERE, "..", "models", "problems", "bicycle_1dof_min_time.yaml")

# --- biodyn -------------------------------------------------------------------
with tempfile.TemporaryDirectory() as tmp:
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        out = subprocess.run([os.path.join(build, "cli", "biodyn"), "optimize", problem, "--intervals", str(N),
                              "--out", os.path.join(tmp, "a"), "--progress", "no", "--json"],
                             check=True, capture_output=True, text=True).stdout
        best = min(best, time.perf_counter() - t0)
    d = json.loads(out)
biodyn_solve = d["solve_time"]

# --- SciPy SLSQP on the SymPy model ------------------------------------------
model = spec_models.get_model("bicycle_1dof")
pvec = model.param_vector()
nu = 4
cache = {"q": model.solve([math.radians(145)], pvec)}


def accel(theta, rate, u):
    q = model.solve([theta], pvec, guess=cache["q"])
    cache["q"] = q
    return model.evaluate_at(q, [rate], u, pvec)["qdd"][0]


# x = [theta (N+1), rate (N+1), u (N+1, 4), T]
nx = 2 * (N + 1) + nu * (N + 1) + 1


def split(x):
    th, w = x[:N + 1], x[N + 1:2 * (N + 1)]
    u = x[2 * (N + 1):2 * (N + 1) + nu * (N + 1)].reshape(N + 1, nu)
    return th, w, u, x[-1]


def node_accels(x):
    th, w, u, _ = split(x)
    return np.array([accel(th[k], w[k], u[k]) for k in range(N + 1)])


def defects(x):
    th, w, u, T = split(x)
    a = node_accels(x)
    h = T / N
    return np.concatenate([th[1:] - th[:-1] - h / 2 * (w[1:] + w[:-1]), w[1:] - w[:-1] - h / 2 * (a[1:] + a[:-1]),
                           [th[-1] - th[0] - 2 * math.pi, w[0]]])


def defects_jacobian(x):
    # The accelerations depend on their own node only: 6 differences per node.
    th, w, u, T = split(x)
    a = node_accels(x)
    h = T / N
    da = np.zeros((N + 1, nx))
    eps = 1e-7
    for k in range(N + 1):
        cols = [k, N + 1 + k] + [2 * (N + 1) + nu * k + j for j in range(nu)]
        for c in cols:
            xp = x.copy()
            xp[c] += eps
            thp, wp, up, _ = split(xp)
            da[k, c] = (accel(thp[k], wp[k], up[k]) - a[k]) / eps
    J = np.zeros((2 * N + 2, nx))
    for k in range(N):
        J[k, k + 1], J[k, k] = 1, -1
        J[k, N + 1 + k] -= h / 2
        J[k, N + 2 + k] -= h / 2
        J[k, -1] = -(w[k] + w[k + 1]) / (2 * N)
        r = N + k
        J[r, N + 2 + k], J[r, N + 1 + k] = 1, -1
        J[r] -= h / 2 * (da[k] + da[k + 1])
        J[r, -1] = -(a[k] + a[k + 1]) / (2 * N)
    J[2 * N, N], J[2 * N, 0] = 1, -1
    J[2 * N + 1, N + 1] = 1
    return J


# The same default guess as biodyn's: constant acceleration from rest over
# a revolution in 0.4 s from 145 deg, zero torques.
T0 = 0.4
s = np.linspace(0, 1, N + 1)
x0 = np.concatenate([math.radians(145) + 2 * math.pi * s ** 2, 4 * math.pi * s / T0, np.zeros(nu * (N + 1)), [T0]])
bounds = [(None, None)] * (2 * (N + 1)) + [(-20, 20)] * (nu * (N + 1)) + [(0.05, 2)]
t0 = time.perf_counter()
res = minimize(lambda x: x[-1], x0, jac=lambda x: np.eye(nx)[-1], method="SLSQP", bounds=bounds,
               constraints=[{"type": "eq", "fun": defects, "jac": defects_jacobian}],
               options={"maxiter": 500, "ftol": 1e-10})
slsqp = time.perf_counter() - t0

print(f"bicycle_1dof minimum-time revolution, trapezoidal, {N} intervals (wall time)")
print(f"  biodyn optimize (Ipopt, exact sparse derivatives): solve {biodyn_solve:8.3f} s, whole command "
      f"{best:6.3f} s, {d['iterations']} iterations, T = {d['final_time']:.6f} s ({d['status']})")
print(f"  SciPy SLSQP (SymPy lambdify, FD Jacobians):         solve {slsqp:8.3f} s, {res.nit} iterations, "
      f"T = {res.x[-1]:.6f} s ({res.message})")
print(f"  ratio: {slsqp / biodyn_solve:.0f} times faster (solve), {slsqp / best:.0f} (whole command)")
