#!/usr/bin/python3
"""SymPy's side of the derive benchmark (bench/compare.sh): the planar chain of
`biodyn-gen chain N` (uniform links of mass m_i, length L_i, inertia
m_i L_i^2/12 about the centre, pinned at the origin, absolute angles q_i from
the downward vertical, gravity g, joint torques u_i conjugate to
q_i - q_(i-1)) derived with sympy.physics.mechanics, then emitted as C code.

    sympy_chain.py METHOD N [--check]     METHOD: kane | lagrange

Prints one JSON line: derive_s (build the system and form the equations of
motion: mass matrix and forcing vector), emit_s (common-subexpression
elimination and C printing of mass matrix and forcing, the counterpart of
biodyn-gen's emission) and ops (count_ops after CSE). Times are CPU seconds
of this process (time.process_time), like derive_bench's. The caller caps the
run time; nothing here runs on a timer.
"""
import json
import sys
import time

import sympy as sp
from sympy.physics import mechanics as me


def chain(n, method):
    q = me.dynamicsymbols(f"q1:{n + 1}")
    qd = me.dynamicsymbols(f"q1:{n + 1}", 1)
    w = me.dynamicsymbols(f"w1:{n + 1}")  # Kane's generalised speeds, w_i = q_i'
    m = sp.symbols(f"m1:{n + 1}")
    L = sp.symbols(f"L1:{n + 1}")
    u = sp.symbols(f"u1:{n + 1}")
    g = sp.Symbol("g")

    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    kane = method == "kane"
    speeds = w if kane else qd
    frames, bodies, loads = [], [], []
    joint = O
    for i in range(n):
        A = N.orientnew(f"A{i + 1}", "Axis", (q[i], N.z))
        A.set_ang_vel(N, speeds[i] * N.z)
        com = joint.locatenew(f"G{i + 1}", -L[i] / 2 * A.y)
        com.set_vel(N, com.pos_from(O).dt(N).subs(dict(zip(qd, speeds))) if kane else com.pos_from(O).dt(N))
        nxt = joint.locatenew(f"P{i + 2}", -L[i] * A.y)
        inertia = me.inertia(A, 0, 0, m[i] * L[i] ** 2 / 12)
        bodies.append(me.RigidBody(f"link{i + 1}", com, A, m[i], (inertia, com)))
        loads.append((com, -m[i] * g * N.y))
        # u_i acts between link i-1 (or the ground) and link i.
        loads.append((A, u[i] * N.z))
        if i > 0:
            loads.append((frames[-1], -u[i] * N.z))
        frames.append(A)
        joint = nxt

    if kane:
        km = me.KanesMethod(N, q_ind=q, u_ind=w, kd_eqs=[qd[i] - w[i] for i in range(n)])
        km.kanes_equations(bodies, loads)
        mass, forcing = km.mass_matrix, km.forcing
    else:
        lagrangian = me.Lagrangian(N, *bodies)
        # Lagrange's method takes forces on points and torques on frames.
        lm = me.LagrangesMethod(lagrangian, q, forcelist=loads, frame=N)
        lm.form_lagranges_equations()
        mass, forcing = lm.mass_matrix, lm.forcing
    return mass, forcing


def check_state(n):
    """q, qd, u of the cross-check (compare.sh passes the same to biodyn eval)."""
    return ([0.3 * ((-1) ** i) + 0.05 * i for i in range(n)], [0.2 - 0.03 * i for i in range(n)],
            [0.1 * ((i % 3) - 1) for i in range(n)])


def check(n, method):
    q, qd, u = check_state(n)
    mass, forcing = chain(n, method)
    qs = me.dynamicsymbols(f"q1:{n + 1}")
    values = {sp.Symbol("g"): 9.81}
    for i in range(n):
        values[sp.Symbol(f"m{i + 1}")] = 1.0
        values[sp.Symbol(f"L{i + 1}")] = 0.5
        values[sp.Symbol(f"u{i + 1}")] = u[i]
    # Rates before coordinates (q' contains q).
    rates = {sp.diff(qs[i], me.dynamicsymbols._t): qd[i] for i in range(n)}
    rates.update({me.dynamicsymbols(f"w{i + 1}"): qd[i] for i in range(n)})
    coords = {qs[i]: q[i] for i in range(n)}
    M = mass.xreplace(rates).xreplace(coords).xreplace(values)
    f = forcing.xreplace(rates).xreplace(coords).xreplace(values)
    import numpy as np
    qdd = np.linalg.solve(np.array(M.evalf(), dtype=float), np.array(f.evalf(), dtype=float).ravel())
    return [float(x) for x in qdd]


def main():
    method, n = sys.argv[1], int(sys.argv[2])
    if method not in ("kane", "lagrange"):
        sys.exit(f"sympy_chain.py: unknown method '{method}' (kane or lagrange)")
    t0 = time.process_time()
    mass, forcing = chain(n, method)
    t1 = time.process_time()
    # Emission: replace the time functions by plain symbols, CSE, C code.
    funcs = sorted(mass.free_symbols | forcing.free_symbols, key=str)
    exprs = list(mass) + list(forcing)
    dyn = sorted(set().union(*(e.atoms(sp.Derivative) for e in exprs)), key=str, reverse=True)
    dyn += sorted(set().union(*(e.atoms(sp.core.function.AppliedUndef) for e in exprs)), key=str)
    plain = {d: sp.Symbol(f"x{k}") for k, d in enumerate(dyn)}
    exprs = [e.xreplace(plain) for e in exprs]
    replacements, reduced = sp.cse(exprs)
    code = "".join(f"const double {s} = {sp.ccode(e)};\n" for s, e in replacements)
    code += "".join(f"out[{k}] = {sp.ccode(e)};\n" for k, e in enumerate(reduced))
    t2 = time.process_time()
    ops = sum(sp.count_ops(e) for _, e in replacements) + sum(sp.count_ops(e) for e in reduced)
    print(json.dumps({"method": method, "N": n, "derive_s": t1 - t0, "emit_s": t2 - t1,
                      "total_s": t2 - t0, "ops_after_cse": int(ops), "code_bytes": len(code),
                      "symbols": len(funcs),
                      **({"check_qdd": check(n, method)} if "--check" in sys.argv[3:] else {})}))


if __name__ == "__main__":
    main()
