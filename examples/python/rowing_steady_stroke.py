"""The rower's steady stroke (seed 000): the study finds the periodic orbit under
T(t) = a0 + a1 sin(2 pi t / P) + b1 cos(2 pi t / P); here the stroke is
simulated again from its fixed point with that torque as a Python callable.
    /usr/bin/python3 examples/python/rowing_steady_stroke.py [OUT_DIR]"""
import math, os, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import biodyn

out = sys.argv[1] if len(sys.argv) > 1 else "results"
s = biodyn.study("rowing_steady_state")
P, T, fp = s.period, s.torque, s.fixed_point
torque = lambda t, q, qd: [T["a0"] + T["a1"] * math.sin(2 * math.pi * t / P) + T["b1"] * math.cos(2 * math.pi * t / P)]
m = biodyn.Model("rowing_legs")
r = m.simulate(t_end=P, q0=[fp["q1"]], qd0=[fp["q1_rate"]], inputs=torque, rtol=1e-10, atol=1e-12)
q1 = [c["name"] for c in m.coordinates].index("q1")
print(f"torque a0 {T['a0']:.4f}, a1 {T['a1']:.4f}, b1 {T['b1']:.4f} N m; knee "
      f"{math.degrees(r.outputs['knee_angle'].min()):.1f} to {math.degrees(r.outputs['knee_angle'].max()):.1f} deg")
print(f"after one period: q1 off by {abs(r.q[-1, q1] - r.q[0, q1]):.2e} rad, "
      f"rate off by {abs(r.qd[-1, q1] - r.qd[0, q1]):.2e} rad/s")
fig, (a, b) = plt.subplots(2, 1, sharex=True)
a.plot(r.time, [math.degrees(k) for k in r.outputs["knee_angle"]]), a.set_ylabel("knee angle [deg]")
b.plot(r.time, r.u[:, 0]), b.set_ylabel("T_knee [N m]"), b.set_xlabel("time [s]")
a.set_title("rowing_legs: the steady stroke"), a.grid(True), b.grid(True)
os.makedirs(out, exist_ok=True)
fig.savefig(os.path.join(out, "rowing_steady_stroke.png"), dpi=100)
