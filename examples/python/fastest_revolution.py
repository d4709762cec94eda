"""The fastest crank revolution from rest with |u| <= 20 N m (seed 001's
switch-angle problem) by direct collocation: the torques come out bang-bang.
    /usr/bin/python3 examples/python/fastest_revolution.py [OUT_DIR]"""
import os, sys
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import biodyn

out = sys.argv[1] if len(sys.argv) > 1 else "results"
here = os.path.dirname(os.path.abspath(__file__))
r = biodyn.optimize(os.path.join(here, "../../models/problems/bicycle_1dof_min_time.yaml"))
print(f"{r.status}: one revolution in {r.final_time:.6f} s ({r.iterations} iterations), "
      f"re-simulated state error {r.max_state_error:.2g}")
saturated = np.mean(np.abs(r.u) > 19.9)               # bang-bang: almost always at a bound
print(f"torques at +-20 N m at {100 * saturated:.0f}% of the points")
fig, axes = plt.subplots(len(r.inputs), 1, sharex=True, figsize=(8, 8))
for j, (ax, name) in enumerate(zip(axes, r.inputs)):
    ax.step(r.time, r.u[:, j], where="mid"), ax.set_ylabel(f"{name} [N m]"), ax.grid(True)
axes[0].set_title(f"fastest revolution: {r.final_time:.4f} s")
axes[-1].set_xlabel("time [s]")
os.makedirs(out, exist_ok=True)
fig.savefig(os.path.join(out, "fastest_revolution.png"), dpi=100)
