"""A user's own model file, loaded at run time (generated, compiled and cached
on first use), then simulated: a pendulum of two links released from rest.
    /usr/bin/python3 examples/python/own_model.py [OUT_DIR]"""
import os, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import biodyn

out = sys.argv[1] if len(sys.argv) > 1 else "results"
here = os.path.dirname(os.path.abspath(__file__))
m = biodyn.Model.from_file(os.path.join(here, "my_double_pendulum.yaml"))
print(m.name, [c["name"] for c in m.coordinates], [p["name"] for p in m.parameters])
r = m.simulate(t_end=5.0, q0={"a1": 1.2, "a2": 0.0}, interval=0.005)
drift = abs(r.energy["total"] - r.energy["total"][0]).max()
print(f"simulated {r.t_end:.1f} s in {r.steps} steps; energy drift {drift:.2e} J")
fig, (a, b) = plt.subplots(2, 1, sharex=True)
a.plot(r.time, r.q[:, 0], label="a1"), a.plot(r.time, r.q[:, 1], label="a2"), a.legend(loc="upper right")
b.plot(r.time, r.energy["kinetic"], label="kinetic"), b.plot(r.time, r.energy["potential"], label="potential")
b.plot(r.time, r.energy["total"], label="total"), b.legend(loc="upper right")
a.set_ylabel("angle [rad]"), b.set_ylabel("energy [J]"), b.set_xlabel("time [s]")
a.set_title(f"{m.name}: released from rest"), a.grid(True), b.grid(True)
os.makedirs(out, exist_ok=True)
fig.savefig(os.path.join(out, "own_model.png"), dpi=100)
