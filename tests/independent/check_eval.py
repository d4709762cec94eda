#!/usr/bin/python3
"""Check `biodyn eval` against the independent reference models of spec_models.py.

    /usr/bin/python3 check_eval.py --biodyn PATH --model NAME [--states 40] [--seed 1] [--preset P]
    PYTHONPATH=build/python /usr/bin/python3 check_eval.py --module --model NAME [...]
    /usr/bin/python3 check_eval.py --self-test [--states 8] [--seed 1] [--model NAME]

CLI mode draws random states (independent coordinates in a range where the loops
close, rates about +-3 rad/s, inputs about +-50 N m, random parameter overrides
for every third state), runs `BIODYN eval MODEL --q .. --qd .. --u .. [--param ..]
--json [--preset P]` once per state and compares with the reference:

  * q (all coordinates): absolute 1e-10 (angles compared modulo 2 pi);
  * constraint_residual <= 1e-12;
  * qd, qdd, reduced_mass_matrix, reduced_forcing, reduced_input_matrix,
    g_matrix, energy.kinetic/potential/total: relative 1e-9, where the error of
    a quantity is max|cli - ref| over its entries divided by
    max(1, max|ref|) (the largest-entry norm of the reference quantity, floored
    at 1 so that quantities near zero are compared absolutely).

Vectors and matrices are matched by the names the CLI prints (coordinates,
independent, inputs), never by position.  Exit 0 with a one-line summary, or
exit 1 with one line per failing quantity (its worst state).
"""

import argparse
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import spec_models as S  # noqa: E402

DEG = S.DEG
TWO_PI = 2.0 * math.pi

# Dependent coordinates: absolute, both sides solve the constraints to ~1e-14.
Q_ABS_TOL = 1e-10
RESIDUAL_TOL = 1e-12
# Everything else: relative to max(1, largest |entry| of the reference quantity),
# per quantity (qd, qdd, each matrix, each energy); 1e-9 leaves room for the
# conditioning of M_r and of the augmented system, not for modelling differences.
REL_TOL = 1e-9

# ---------------------------------------------------------------------------
# Random states
# ---------------------------------------------------------------------------


def _scale(lo, hi):
    return ("scale", lo, hi)


def _uniform(lo, hi):
    return ("uniform", lo, hi)


def override_ranges(mdef):
    """Parameter overrides drawn for some states; ranges keep the loops closable
    on the whole sampled range and the branch well separated."""
    name = mdef.name
    if name == "rowing_legs":
        r = {k: _scale(0.8, 1.2) for k in ("m1", "m2", "m3", "I1", "I2", "Lc1", "Lc2")}
        r.update(g=_uniform(9.0, 10.0), L1=_uniform(0.40, 0.421), L2=_uniform(0.432, 0.45))
        return r
    if name == "four_bar":
        r = {k: _scale(0.5, 2.0) for k in ("m1", "m2", "m3")}
        r.update({k: _scale(0.95, 1.05) for k in ("l0", "l1", "l2", "l3")})
        r.update(c=_uniform(0.0, 0.5), g=_uniform(9.0, 10.0))
        return r
    if name.startswith("pendulum_chain_"):
        r = {k: _scale(0.5, 2.0) for k in mdef.params if k != "g"}
        r["g"] = _uniform(9.0, 10.0)
        return r
    if name.startswith("bicycle_"):
        keys = ["m1", "m2", "m5", "r1", "r2", "r5", "l1", "l2", "l5"]
        if mdef.three_dof:
            keys += ["m3", "m4", "r3", "r4", "l3", "l4"]
        r = {k: _scale(0.9, 1.1) for k in keys}
        r.update(c0=_uniform(-2.0, 2.0), c1=_uniform(0.0, 0.5), c2=_uniform(0.0, 0.05),
                 J_f=_uniform(0.0, 0.5), g=_uniform(9.0, 10.0),
                 xi=_uniform(15 * DEG, 90 * DEG),
                 d=_uniform(0.5, 0.8 if mdef.three_dof else 0.62))
        return r
    return {}


def draw_overrides(rng, model, preset):
    mdef = model.mdef
    ranges = override_ranges(mdef)
    fixed_by_preset = set(mdef.presets.get(preset, {})) if preset else set()
    keys = sorted(k for k in ranges if k not in fixed_by_preset)
    for _ in range(100):
        chosen = rng.choice(keys, size=min(len(keys), int(rng.integers(1, 4))), replace=False)
        ov = {}
        for k in chosen:
            kind, lo, hi = ranges[k]
            v = rng.uniform(lo, hi)
            ov[k] = float(mdef.params[k] * v if kind == "scale" else v)
        if _overrides_ok(model, ov, preset):
            return ov
    return {}


def _overrides_ok(model, ov, preset):
    mdef = model.mdef
    p = model.pdict(model.param_vector(ov, preset))
    if mdef.name.startswith("bicycle_") and not mdef.three_dof:
        # One-DOF legs must reach the pedal all round the crank circle.
        margin = 0.03
        return (p["d"] + p["l5"] < p["l1"] + p["l2"] - margin
                and p["d"] - p["l5"] > abs(p["l1"] - p["l2"]) + margin)
    if mdef.name == "rowing_legs":
        return p["L1"] < p["L2"]
    return True


def draw_independent(rng, model, pvec, foot_range="closure"):
    """Independent coordinates in the physically sensible range of each model."""
    mdef = model.mdef
    name = mdef.name
    if name == "rowing_legs":
        return np.array([rng.uniform(55 * DEG, 100 * DEG)])
    if name == "four_bar":
        return np.array([rng.uniform(0.0, TWO_PI)])
    if name.startswith("pendulum_chain_"):
        return rng.uniform(-math.pi, math.pi, size=len(model.independent))
    if name == "bicycle_1dof":
        return np.array([rng.uniform(0.0, TWO_PI)])
    if name == "bicycle_3dof":
        p = model.pdict(pvec)
        for _ in range(100000):
            qind = np.array([rng.uniform(-math.pi, math.pi), rng.uniform(-math.pi, math.pi),
                             rng.uniform(0.0, TWO_PI)])
            if not mdef.closes(model, qind, pvec, margin=0.03):
                continue
            if foot_range != "closure":
                g1, g2 = ((p["gamma1"], p["gamma2"]) if foot_range == "params"
                          else (15 * DEG, 240 * DEG))
                q = model.solve(qind, pvec)
                Q = dict(zip(model.coords, q))
                ok = all(g1 <= (math.pi - Q["theta2_" + s] + Q["theta3_" + s]) % TWO_PI <= g2
                         for s in ("l", "r"))
                if not ok:
                    continue
            return qind
        raise RuntimeError("could not draw a closable bicycle_3dof state")
    raise KeyError(name)


def draw_state(rng, model, k, preset, foot_range="closure", with_overrides=True):
    ov = draw_overrides(rng, model, preset) if (with_overrides and k % 3 == 2) else {}
    pvec = model.param_vector(ov, preset)
    qind = draw_independent(rng, model, pvec, foot_range)
    qdind = rng.uniform(-3.0, 3.0, size=len(model.independent))
    u = rng.uniform(-50.0, 50.0, size=len(model.inputs))
    return dict(qind=qind, qdind=qdind, u=u, overrides=ov, pvec=pvec)


def describe_state(model, st):
    q = ",".join("%s=%.17g" % (c, v) for c, v in zip(model.independent, st["qind"]))
    qd = ",".join("%s=%.17g" % (c, v) for c, v in zip(model.independent, st["qdind"]))
    u = ",".join("%s=%.17g" % (c, v) for c, v in zip(model.inputs, st["u"]))
    s = "--q %s --qd %s --u %s" % (q, qd, u)
    if st["overrides"]:
        s += " --param " + ",".join("%s=%.17g" % kv for kv in sorted(st["overrides"].items()))
    return s


# ---------------------------------------------------------------------------
# CLI mode
# ---------------------------------------------------------------------------


def run_cli(biodyn, model, st, preset):
    def kv(names, vals):
        return ",".join("%s=%r" % (n, float(v)) for n, v in zip(names, vals))

    cmd = [biodyn, "eval", model.name,
           "--q", kv(model.independent, st["qind"]),
           "--qd", kv(model.independent, st["qdind"]),
           "--u", kv(model.inputs, st["u"])]
    if st["overrides"]:
        cmd += ["--param", ",".join("%s=%r" % (k, float(v)) for k, v in sorted(st["overrides"].items()))]
    if preset:
        cmd += ["--preset", preset]
    cmd.append("--json")
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    if proc.returncode != 0:
        msg = (proc.stderr.strip() or proc.stdout.strip()).splitlines()
        raise RuntimeError("exit %d: %s" % (proc.returncode, msg[-1] if msg else "(no output)"))
    try:
        return json.loads(proc.stdout)
    except ValueError as exc:
        raise RuntimeError("output is not JSON (%s): %.200s" % (exc, proc.stdout))


def run_module(model, st, preset):
    """The same as run_cli, through the Python module (biodyn.Model.eval): a dict
    with the keys of `biodyn eval --json`, for compare()."""
    import biodyn  # PYTHONPATH=build/python (the ctest registration sets it)

    m = biodyn.Model(model.name, preset=preset, parameters={k: float(v) for k, v in st["overrides"].items()} or None)
    r = m.eval(q=dict(zip(model.independent, st["qind"])), qd=dict(zip(model.independent, st["qdind"])),
               u=dict(zip(model.inputs, st["u"])))
    # In the shapes of docs/outputs.md, as `biodyn eval --json` writes them.
    independent = set(m.independent)
    return {"model": r.model,
            "coordinates": [{"name": c, "independent": c in independent} for c in r.coordinates],
            "inputs": [{"name": u} for u in r.inputs],
            "q": r.q, "qd": r.qd, "qdd": r.qdd, "reduced_mass_matrix": r.reduced_mass_matrix,
            "reduced_forcing": r.reduced_forcing, "reduced_input_matrix": r.reduced_input_matrix,
            "g_matrix": r.g_matrix, "energy": r.energy,
            "outputs": [{"name": k, "value": v} for k, v in r.outputs.items()],
            "constraint_residual": r.constraint_residual}


def _reorder_vector(values, names, wanted, what):
    if values is None or len(values) != len(names):
        raise ValueError("%s has %s entries, expected %d" % (what, "no" if values is None else len(values), len(names)))
    idx = {n: i for i, n in enumerate(names)}
    return np.array([float(values[idx[w]]) for w in wanted])


def _reorder_matrix(rows, row_names, col_names, want_rows, want_cols, what):
    a = np.array(rows, dtype=float).reshape(len(row_names), len(col_names)) if len(row_names) and len(col_names) else np.zeros((len(row_names), len(col_names)))
    ri = [row_names.index(r) for r in want_rows]
    ci = [col_names.index(c) for c in want_cols]
    return a[np.ix_(ri, ci)]


def compare(model, ref, out, check_outputs):
    """Return {quantity: (error, tolerance, detail)} for one state.  Error of a
    relative quantity is max|cli - ref| / max(1, max|ref|)."""
    results = {}
    # docs/outputs.md: lists of {name, unit} objects; the matrices' rows are
    # the independent coordinates in model order.
    coords = [c["name"] for c in out.get("coordinates") or []]
    indep = [c["name"] for c in out.get("coordinates") or [] if c.get("independent")]
    inputs = [u["name"] for u in out.get("inputs") or []]
    if sorted(coords) != sorted(model.coords):
        raise ValueError("coordinates %s, expected (any order) %s" % (coords, model.coords))
    if sorted(indep) != sorted(model.independent):
        raise ValueError("independent %s, expected (any order) %s" % (indep, model.independent))
    if sorted(inputs) != sorted(model.inputs):
        raise ValueError("inputs %s, expected (any order) %s" % (inputs, model.inputs))
    if out.get("model") != model.name:
        raise ValueError("model %r, expected %r" % (out.get("model"), model.name))

    # q: absolute, angles modulo 2 pi.
    q_cli = _reorder_vector(out.get("q"), coords, model.coords, "q")
    diff = q_cli - ref["q"]
    for i, c in enumerate(model.coords):
        if model.mdef.is_angle(c):
            diff[i] = (diff[i] + math.pi) % TWO_PI - math.pi
    i = int(np.argmax(np.abs(diff)))
    results["q"] = (float(abs(diff[i])), Q_ABS_TOL,
                    "%s: cli %.17g ref %.17g" % (model.coords[i], q_cli[i], ref["q"][i]))

    res = out.get("constraint_residual")
    res = 0.0 if (res is None and model.ncon == 0) else res
    results["constraint_residual"] = (float("inf") if res is None else abs(float(res)), RESIDUAL_TOL,
                                      "cli value %r" % (res,))

    def rel(name, cli, refv, labels):
        cli = np.atleast_1d(np.asarray(cli, dtype=float))
        refv = np.atleast_1d(np.asarray(refv, dtype=float))
        d = np.abs(cli - refv)
        scale = max(1.0, float(np.max(np.abs(refv)))) if refv.size else 1.0
        if not d.size:
            results[name] = (0.0, REL_TOL, "")
            return
        k = np.unravel_index(int(np.argmax(d)), d.shape)
        results[name] = (float(d[k]) / scale, REL_TOL,
                         "%s: cli %.17g ref %.17g (scale %.3g)" % (labels(k), cli[k], refv[k], scale))

    coord_label = lambda k: model.coords[k[0]]
    rel("qd", _reorder_vector(out.get("qd"), coords, model.coords, "qd"), ref["qd"], coord_label)
    rel("qdd", _reorder_vector(out.get("qdd"), coords, model.coords, "qdd"), ref["qdd"], coord_label)
    ni, nu = model.independent, model.inputs
    rel("reduced_mass_matrix",
        _reorder_matrix(out.get("reduced_mass_matrix"), indep, indep, ni, ni, "reduced_mass_matrix"),
        ref["Mr"], lambda k: "[%s,%s]" % (ni[k[0]], ni[k[1]]))
    rel("reduced_forcing", _reorder_vector(out.get("reduced_forcing"), indep, ni, "reduced_forcing"),
        ref["Fr"], lambda k: ni[k[0]])
    for key, refkey in (("reduced_input_matrix", "Br"), ("g_matrix", "G")):
        rel(key, _reorder_matrix(out.get(key), indep, inputs, ni, nu, key), ref[refkey],
            lambda k: "[%s,%s]" % (ni[k[0]], nu[k[1]]))
    energy = out.get("energy") or {}
    for key in ("kinetic", "potential", "total"):
        if key not in energy:
            raise ValueError("energy.%s missing" % key)
        rel("energy." + key, energy[key], ref[key], lambda k: key)
    if check_outputs:
        for key, val in ((o["name"], o.get("value")) for o in out.get("outputs") or []):
            if key in ref["outputs"] and isinstance(val, (int, float)):
                rel("outputs." + key, val, ref["outputs"][key], lambda k: key)
    return results


def cli_main(args):
    model = S.get_model(args.model)
    if args.preset and args.preset not in model.mdef.presets:
        print("FAIL model=%s: the reference knows no preset %r (known: %s)"
              % (model.name, args.preset, ", ".join(sorted(model.mdef.presets)) or "none"))
        return 1
    if not args.module and not (os.path.isfile(args.biodyn) and os.access(args.biodyn, os.X_OK)):
        print("FAIL model=%s quantity=cli: %s is not an executable file" % (model.name, args.biodyn))
        return 1
    rng = np.random.default_rng(args.seed)
    worst = {}      # quantity -> (error, tol, state index, detail)
    failed = {}     # quantity -> number of failing states
    states = []
    t0 = time.time()
    for k in range(args.states):
        st = draw_state(rng, model, k, args.preset, args.foot_range)
        states.append(st)
        ref = model.evaluate_vectors(st["qind"], st["qdind"], st["u"], st["pvec"])
        try:
            out = run_module(model, st, args.preset) if args.module else run_cli(args.biodyn, model, st, args.preset)
            results = compare(model, ref, out, args.check_outputs)
        except (RuntimeError, ValueError, KeyError, TypeError, OSError, subprocess.TimeoutExpired) as exc:
            results = {"cli": (float("inf"), 0.0, str(exc))}
        for qname, (err, tol, detail) in results.items():
            if qname not in worst or err > worst[qname][0] or (math.isnan(err) and not math.isnan(worst[qname][0])):
                worst[qname] = (err, tol, k, detail)
            if not (err <= tol):
                failed[qname] = failed.get(qname, 0) + 1
    if failed:
        for qname in sorted(failed):
            err, tol, k, detail = worst[qname]
            print("FAIL model=%s%s quantity=%s: %d/%d states fail; worst state #%d [%s]: "
                  "error %.3g > tol %.1g; %s"
                  % (model.name, " preset=" + args.preset if args.preset else "", qname,
                     failed[qname], args.states, k, describe_state(model, states[k]), err, tol, detail))
        return 1
    summary = " ".join("%s=%.2g" % (q, worst[q][0]) for q in worst)
    print("OK model=%s%s states=%d (%.1fs) max error: %s"
          % (model.name, " preset=" + args.preset if args.preset else "", args.states,
             time.time() - t0, summary))
    return 0


# ---------------------------------------------------------------------------
# Self-test of the reference (no CLI needed)
# ---------------------------------------------------------------------------


def _rel(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return float(np.max(np.abs(a - b))) / max(1.0, float(np.max(np.abs(b)))) if b.size else 0.0


def trajectory_derivatives(model, st, ref, h):
    """Integrate the reduced equations with RK4 over t in {-2h, -h, h, 2h} (constant u)
    and return five-point central differences of the total energy and of the full
    velocity vector at t = 0."""
    pvec, u = st["pvec"], st["u"]

    def f(y, guess):
        ni = len(model.ind)
        r = model.evaluate_vectors(y[:ni], y[ni:], u, pvec, guess=guess)
        return np.concatenate([y[ni:], r["qdd"][model.ind]]), r["q"]

    def step(y, dt, guess):
        k1, g1 = f(y, guess)
        k2, g2 = f(y + dt / 2 * k1, g1)
        k3, _ = f(y + dt / 2 * k2, g2)
        k4, _ = f(y + dt * k3, g2)
        return y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

    y0 = np.concatenate([st["qind"], st["qdind"]])
    ni = len(model.ind)
    energies, velocities = {}, {}
    for sign in (1, -1):
        y, guess = y0.copy(), ref["q"]
        for j in (1, 2):
            y = step(y, sign * h, guess)
            r = model.evaluate_vectors(y[:ni], y[ni:], u, pvec, guess=guess)
            guess = r["q"]
            energies[sign * j] = r["total"]
            velocities[sign * j] = r["qd"]

    def d5(v):
        return (v[-2] - 8 * v[-1] + 8 * v[1] - v[2]) / (12 * h)

    return d5(energies), d5(velocities)


def self_test(args):
    names = [args.model] if args.model else S.ALL_MODELS
    cases = []
    for name in names:
        cases.append((name, None))
        mdef = S.get_model(name).mdef
        for preset in ("recumbent", "raised"):
            if preset in mdef.presets:
                cases.append((name, preset))
    all_ok = True
    for name, preset in cases:
        t0 = time.time()
        model = S.get_model(name)
        rng = np.random.default_rng(args.seed)
        worst = {}
        checks = []

        def record(key, err, tol):
            worst[key] = max(worst.get(key, 0.0), err)
            checks.append((key, err, tol))

        for k in range(args.states):
            st = draw_state(rng, model, k, preset, args.foot_range)
            ref = model.evaluate_vectors(st["qind"], st["qdind"], st["u"], st["pvec"])
            q, qd, qdd, p = ref["q"], ref["qd"], ref["qdd"], st["pvec"]
            # Constraints close at position, velocity and acceleration level.
            if model.ncon:
                record("Phi", float(np.max(np.abs(model.Phi(q, p)))), 1e-14)
                record("Phi_q*qd", _rel(ref["Phi_q"] @ qd, np.zeros(model.ncon)) /
                       max(1.0, float(np.max(np.abs(qd)))), 1e-14)
                record("Phi_q*qdd-gamma", _rel(ref["Phi_q"] @ qdd, ref["gamma"]), 1e-11)
            # Reduced (projected) accelerations against the augmented multiplier system.
            record("qdd reduced vs augmented", _rel(ref["qdd_reduced"], qdd), 1e-11)
            # G u + f = q_ind'' (the g-matrix splits the reduced equations).
            f_free = np.linalg.solve(ref["Mr"], ref["Fr"])
            record("G u + f vs qdd_ind", _rel(f_free + ref["G"] @ st["u"], qdd[model.ind]), 1e-11)
            # Symbolic Hessian mass matrix against complex-step body Jacobians.
            record("M hessian vs complex-step", _rel(ref["M"], model.mass_matrix_complex_step(q, p)), 1e-13)
            # Energy balance and accelerations along the motion (RK4, finite differences).
            h = 1e-3 / max(1.0, float(np.max(np.abs(qd))), math.sqrt(float(np.max(np.abs(qdd)))))
            dE, dqd = trajectory_derivatives(model, st, ref, h)
            power = float(qd @ (ref["B"] @ st["u"] + model.passive(q, qd, p)))
            scale = max(1.0, abs(power), float(np.max(np.abs(ref["M"] @ qdd * qd))))
            record("dE/dt vs input power", abs(dE - power) / scale, 1e-7)
            record("qdd vs d(qd)/dt", _rel(dqd, qdd), 1e-7)
            # Continuation against closed form where one exists.
            pd = model.pdict(p)
            if name == "four_bar":
                t2, t3 = S.FourBar.closed_form(q[0], pd)
                record("continuation vs closed form",
                       max(abs((q[1] - t2 + math.pi) % TWO_PI - math.pi),
                           abs((q[2] - t3 + math.pi) % TWO_PI - math.pi)), 1e-12)
            if name == "rowing_legs":
                q2 = math.acos(pd["L1"] * math.sin(q[0]) / pd["L2"])
                q3 = pd["L1"] * math.cos(q[0]) + pd["L2"] * math.sin(q2)
                record("continuation vs closed form", max(abs(q[1] - q2), abs(q[2] - q3)), 1e-12)
        # Reference values printed in the spec (rounded there, hence the tolerances).
        p0 = model.param_vector(None, preset)
        if name == "rowing_legs":
            q = model.solve([66.6 * DEG], p0)
            record("spec catch q2 [deg]", abs(math.degrees(q[1]) - 26.57), 0.005)
            record("spec catch q3 [m]", abs(q[2] - 0.3604), 0.00005)
        if name == "four_bar":
            q = model.solve([90 * DEG], p0)
            record("spec theta2 at 90 deg [deg]", abs(math.degrees(q[1]) - 19.33), 0.005)
            record("spec theta3 at 90 deg [deg]", abs(math.degrees(q[2]) - 85.29), 0.005)
        if name == "pendulum_chain_1":
            # Uniform rod about its end: (m L^2/3) q'' = u - m g (L/2) sin q.
            pd = model.pdict(p0)
            m, L, g = pd["m1"], pd["L1"], pd["g"]
            r = model.evaluate_vectors([0.7], [1.3], [2.0], p0)
            record("analytic pendulum qdd", _rel(r["qdd"], [(2.0 - m * g * L / 2 * math.sin(0.7)) / (m * L * L / 3)]), 1e-13)
            record("analytic pendulum energy",
                   _rel([r["kinetic"], r["potential"]],
                        [m * L * L / 6 * 1.3 ** 2, -m * g * L / 2 * math.cos(0.7)]), 1e-13)
        if name == "bicycle_1dof" and preset is None:
            # Seed Table 2.1: minimum knee angle 62 deg at crank 85 deg; the spec says
            # Table A.1 reproduces Table 2.1 "within about 3 deg".
            crank = np.arange(0.0, 360.0, 0.5)
            knee = []
            for c in crank:
                Q = dict(zip(model.coords, model.solve([c * DEG], p0)))
                knee.append(math.degrees((Q["theta1_l"] + math.pi - Q["theta2_l"]) % TWO_PI))
            kmin = int(np.argmin(knee))
            record("Table 2.1 min knee angle [deg]", abs(knee[kmin] - 62.0), 3.0)
            record("Table 2.1 crank at min knee [deg]", abs(crank[kmin] - 85.0), 3.0)
        failed = [(key, err, tol) for key, err, tol in checks if not (err <= tol)]
        status = "PASS" if not failed else "FAIL"
        all_ok &= not failed
        print("%s %s%s (%d states, %.1fs): %s"
              % (status, name, " preset=" + preset if preset else "", args.states, time.time() - t0,
                 "; ".join("%s %.2g" % kv for kv in worst.items())))
        for key, err, tol in failed[:10]:
            print("    failed: %s = %.3g > %.1g" % (key, err, tol))
    print("self-test %s" % ("passed" if all_ok else "FAILED"))
    return 0 if all_ok else 1


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--biodyn", help="path of the biodyn executable")
    ap.add_argument("--model", help="model name (e.g. rowing_legs, four_bar, pendulum_chain_10)")
    ap.add_argument("--states", type=int, default=None, help="number of random states (40; self-test 8)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--preset", default=None, help="named parameter set, passed on as --preset")
    ap.add_argument("--foot-range", choices=["closure", "params", "seed"], default="closure",
                    help="bicycle_3dof: draw theta3 where the loop closes (default), or also inside "
                         "[gamma1, gamma2] of the parameters, or inside the seed-compatible range")
    ap.add_argument("--check-outputs", action="store_true",
                    help="also compare `outputs` entries whose names the reference knows")
    ap.add_argument("--module", action="store_true",
                    help="evaluate through the Python module biodyn (on PYTHONPATH) instead of the CLI")
    ap.add_argument("--self-test", action="store_true", help="check the reference itself, no CLI")
    args = ap.parse_args()
    if args.self_test:
        if args.states is None:
            args.states = 8
        return self_test(args)
    if not (args.biodyn or args.module) or not args.model:
        ap.error("--biodyn PATH or --module, and --model, are required (or --self-test)")
    if args.states is None:
        args.states = 40
    return cli_main(args)


if __name__ == "__main__":
    sys.exit(main())
