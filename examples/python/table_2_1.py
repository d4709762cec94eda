"""Table 2.1 of seed 001: the extremal hip, calf and knee angles of the upright
cyclist over a crank revolution, from one vectorised evaluation of bicycle_1dof.
    /usr/bin/python3 examples/python/table_2_1.py [OUT_DIR]"""
import os, sys
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import biodyn

out = sys.argv[1] if len(sys.argv) > 1 else "results"
m = biodyn.Model("bicycle_1dof")
crank = np.radians(np.arange(0, 360, 0.01))           # theta4, 0.01 deg apart
r = m.eval_many(crank)                                # loops closed at every angle, in C++
names = [c["name"] for c in m.coordinates]
angles = {"theta1 (hip)": r.q[:, names.index("theta1_l")], "theta2 (calf)": r.q[:, names.index("theta2_l")],
          "knee": r.outputs["knee_l"]}
print(f"{'angle':14} {'min':>8} {'at crank':>9} {'max':>8} {'at crank':>9}   [deg]")
for name, a in angles.items():
    lo, hi = np.argmin(a), np.argmax(a)
    print(f"{name:14} {np.degrees(a[lo]):8.2f} {np.degrees(crank[lo]):9.2f} {np.degrees(a[hi]):8.2f} "
          f"{np.degrees(crank[hi]):9.2f}")
    plt.plot(np.degrees(crank), np.degrees(a), label=name)
plt.xlabel("crank angle theta4 [deg]"), plt.ylabel("angle [deg]"), plt.grid(True)
plt.title("bicycle_1dof, upright: Table 2.1 of seed 001"), plt.legend(loc="upper right")
os.makedirs(out, exist_ok=True)
plt.savefig(os.path.join(out, "table_2_1.png"), dpi=100)
