"""Independent reference models for biodyn, hand-coded from /work/shared/spec/models.md.

Nothing here reads the project's model files (models/*.yaml) or uses the C++
generator: every body, constraint and input of sections 1 to 4 of the spec (and
the four-bar and pendulum-chain definitions of the test brief) is typed in by
hand below, and the equations of motion are derived with a plain Lagrange
derivation in SymPy (no sympy.physics.mechanics):

    T = sum_b 1/2 m_b |v_b|^2 + 1/2 I_b w_b^2,   v_b = d(r_b)/dq q',  w_b = d(angle_b)/dq q'
    V = sum_b m_b g y_b                          (zero at y = 0)
    M = d^2 T / dq'^2
    F = -(d(M q')/dq) q' + dT/dq - dV/dq + Q_passive
    B = (d c/dq)^T, c = the angles work-conjugate to the inputs
    Phi_q = dPhi/dq,  gamma = -(d(Phi_q q')/dq) q'

so that M q'' = F + B u + Phi_q^T lambda,  Phi_q q'' = gamma.

Units: SI, angles in radians (parameters such as xi too).

Usage:
    model = get_model("four_bar")           # derives and lambdifies once (cached)
    res = model.evaluate({"theta1": 1.0}, {"theta1": 2.0}, {"tau": 3.0}, {"c": 0.1})
"""

import math
from functools import lru_cache

import numpy as np
import sympy as sp

DEG = math.pi / 180.0


def _e(a):
    """Unit vector e(a) = (cos a, sin a) as a SymPy column."""
    return sp.Matrix([sp.cos(a), sp.sin(a)])


class Body:
    """One rigid body: mass, central inertia, COM position (2-vector of q, p) and
    body angle (its time derivative is the angular velocity).  A mass of 0 with a
    nonzero inertia models a pure rotor (the flywheel J_f)."""

    def __init__(self, name, mass, inertia, com, angle):
        self.name = name
        self.mass = sp.sympify(mass)
        self.inertia = sp.sympify(inertia)
        self.com = sp.Matrix(com)
        self.angle = sp.sympify(angle)


class ModelDef:
    """Everything the spec says about one model, in symbolic form.

    Subclasses fill: name, coords, independent, inputs, params (name -> default),
    presets, gravity_param, and implement build(q, qd, p) returning
    (bodies, constraints, input_angles, passive_force), plus initial_guess()
    and branch_ok()."""

    name = None
    coords = []
    independent = []
    inputs = []
    params = {}
    presets = {}
    angular = None  # coordinate names that are angles (default: all)

    def is_angle(self, cname):
        return self.angular is None or cname in self.angular

    # --- to be provided by subclasses -------------------------------------
    def build(self, q, qd, p):
        raise NotImplementedError

    def initial_guess(self, model, qind, pvec):
        """Full q vector near the right branch (numeric), to be polished by Newton."""
        raise NotImplementedError

    def branch_ok(self, model, q, pvec):
        return True, ""

    def outputs(self, model, res):
        return {}


# ---------------------------------------------------------------------------
# 1. rowing_legs (spec section 1)
# ---------------------------------------------------------------------------
class RowingLegs(ModelDef):
    name = "rowing_legs"
    coords = ["q1", "q2", "q3"]
    independent = ["q1"]
    inputs = ["T_knee"]
    params = dict(m1=6.47, m2=15.0, m3=51.6, L1=0.421, L2=0.432, Lc1=0.182,
                  Lc2=0.187, I1=0.1045, I2=0.2928, g=9.81)
    angular = {"q1", "q2"}
    # Catch (spec section 1): q1 = 66.6 deg -> q2 = 26.57 deg, q3 = 0.3604 m.
    reference = {"q1": 66.6 * DEG, "q2": 26.57 * DEG, "q3": 0.3604}

    def build(self, q, qd, p):
        q1, q2, q3 = q
        K = p["L1"] * _e(q1)
        thigh_dir = sp.Matrix([sp.sin(q2), -sp.cos(q2)])
        bodies = [
            Body("shank", p["m1"], p["I1"], (p["L1"] - p["Lc1"]) * _e(q1), q1),
            Body("thigh", p["m2"], p["I2"], K + (p["L2"] - p["Lc2"]) * thigh_dir, q2),
            Body("torso", p["m3"], 0, [q3, 0], 0),
        ]
        constraints = [p["L1"] * sp.sin(q1) - p["L2"] * sp.cos(q2),
                       q3 - p["L1"] * sp.cos(q1) - p["L2"] * sp.sin(q2)]
        input_angles = [sp.pi / 2 + q2 - q1]          # knee angle
        passive = sp.zeros(3, 1)
        return bodies, constraints, input_angles, passive

    def initial_guess(self, model, qind, pvec):
        # Continuation from the catch along q1 (steps <= 1 deg), Newton each step.
        ref = np.array([self.reference[c] for c in self.coords])
        return model.continuation(ref, qind, pvec, max_step=1.0 * DEG)

    def branch_ok(self, model, q, pvec):
        # The catch has q2 > 0; q2 = 0 would need L1 sin q1 = L2 (> L1), so the
        # branch never changes: q2 must stay in (0, pi/2).
        if 0.0 < q[1] < math.pi / 2:
            return True, ""
        return False, "q2 = %.6g rad outside (0, pi/2)" % q[1]

    def outputs(self, model, res):
        q, qd, qdd = res["q"], res["qd"], res["qdd"]
        p = res["params"]
        knee = math.pi / 2 + q[1] - q[0]
        power = p["m3"] * qdd[2] * qd[2]
        return {"knee": knee, "knee_angle": knee, "slider_power": power, "P_slider": power,
                "power_slider": power}


# ---------------------------------------------------------------------------
# 2. four_bar (defined by the test brief)
# ---------------------------------------------------------------------------
class FourBar(ModelDef):
    name = "four_bar"
    coords = ["theta1", "theta2", "theta3"]
    independent = ["theta1"]
    inputs = ["tau"]
    params = dict(g=9.81, l0=0.8, l1=0.3, l2=0.9, l3=0.6, m1=1.0, m2=2.0, m3=1.5, c=0.05)
    reference = {"theta1": 90.0 * DEG, "theta2": 19.33 * DEG, "theta3": 85.29 * DEG}

    def build(self, q, qd, p):
        t1, t2, t3 = q
        D = sp.Matrix([p["l0"], 0])
        B = p["l1"] * _e(t1)
        C_coupler = B + p["l2"] * _e(t2)
        C_rocker = D + p["l3"] * _e(t3)
        bodies = [
            Body("crank", p["m1"], p["m1"] * p["l1"] ** 2 / 12, B / 2, t1),
            Body("coupler", p["m2"], p["m2"] * p["l2"] ** 2 / 12, (B + C_coupler) / 2, t2),
            Body("rocker", p["m3"], p["m3"] * p["l3"] ** 2 / 12, (D + C_rocker) / 2, t3),
        ]
        constraints = list(C_coupler - C_rocker)
        input_angles = [t1]
        passive = sp.Matrix([-p["c"] * qd[0], 0, 0])
        return bodies, constraints, input_angles, passive

    def initial_guess(self, model, qind, pvec):
        ref = np.array([self.reference[c] for c in self.coords])
        return model.continuation(ref, qind, pvec, max_step=2.0 * DEG)

    def branch_ok(self, model, q, pvec):
        p = model.pdict(pvec)
        B = p["l1"] * np.array([math.cos(q[0]), math.sin(q[0])])
        C = B + p["l2"] * np.array([math.cos(q[1]), math.sin(q[1])])
        D = np.array([p["l0"], 0.0])
        cross = (D - B)[0] * (C - B)[1] - (D - B)[1] * (C - B)[0]
        if cross > 0:
            return True, ""
        return False, "C not above line B-D (elbow down)"

    @staticmethod
    def closed_form(theta1, p):
        """Elbow-up solution by circle intersection (used only as a cross-check)."""
        B = p["l1"] * np.array([math.cos(theta1), math.sin(theta1)])
        D = np.array([p["l0"], 0.0])
        C = circle_intersection_left(B, D, p["l2"], p["l3"])
        return math.atan2(*(C - B)[::-1]), math.atan2(*(C - D)[::-1])


# ---------------------------------------------------------------------------
# 3. pendulum_chain_N (spec section 4, definition of the test brief)
# ---------------------------------------------------------------------------
class PendulumChain(ModelDef):
    def __init__(self, n):
        self.n = n
        self.name = "pendulum_chain_%d" % n
        self.coords = ["q%d" % (i + 1) for i in range(n)]
        self.independent = list(self.coords)
        self.inputs = ["u%d" % (i + 1) for i in range(n)]
        self.params = {"g": 9.81}
        for i in range(n):
            self.params["m%d" % (i + 1)] = 1.0
        for i in range(n):
            self.params["L%d" % (i + 1)] = 0.5
        self.presets = {}

    def build(self, q, qd, p):
        bodies = []
        joint = sp.Matrix([0, 0])
        for i in range(self.n):
            m, L = p["m%d" % (i + 1)], p["L%d" % (i + 1)]
            d = sp.Matrix([sp.sin(q[i]), -sp.cos(q[i])])
            bodies.append(Body("link%d" % (i + 1), m, m * L ** 2 / 12, joint + L / 2 * d, q[i]))
            joint = joint + L * d
        input_angles = [q[i] - (q[i - 1] if i > 0 else 0) for i in range(self.n)]
        return bodies, [], input_angles, sp.zeros(self.n, 1)

    def initial_guess(self, model, qind, pvec):
        return np.array(qind, dtype=float)


# ---------------------------------------------------------------------------
# 4. bicycle_1dof and bicycle_3dof (spec sections 2, 3, 5)
# ---------------------------------------------------------------------------
_BICYCLE_PARAMS = dict(l1=0.40, l2=0.45, l5=0.17, m1=2.83, m2=2.77, m5=1.70,
                       r1=0.07, r2=0.05, r5=0.01, d=0.60, xi=85.0 * DEG, g=9.8,
                       c0=0.0, c1=0.0, c2=0.0, J_f=0.0)
_FOOT_PARAMS = dict(l3=0.21, l4=0.07, m3=1.82, m4=0.64, r3=0.04, r4=0.04,
                    gamma1=70.0 * DEG, gamma2=140.0 * DEG)
_SEAT_PRESETS = {
    "upright": dict(d=0.60, xi=85.0 * DEG),
    # Spec: "Recumbent: xi = 20 deg" (d is left at its value, 0.6 m by default).
    "recumbent": dict(xi=20.0 * DEG),
}


def _cyl(m, r, l):
    return m * (3 * r ** 2 + l ** 2) / 12


def circle_intersection_left(P, H, a, b):
    """Point K with |K - P| = a, |H - K| = b, to the left of the directed line P -> H."""
    dv = H - P
    dist = float(np.hypot(*dv))
    if not (abs(a - b) < dist < a + b):
        raise ValueError("loop does not close: distance %.6g m outside (%.6g, %.6g)"
                         % (dist, abs(a - b), a + b))
    u = dv / dist
    n = np.array([-u[1], u[0]])
    along = (a * a - b * b + dist * dist) / (2 * dist)
    h = math.sqrt(max(a * a - along * along, 0.0))
    return P + along * u + h * n


class Bicycle(ModelDef):
    """Both legs share the hip H = d e(xi); the right pedal is at theta4 + pi."""

    def __init__(self, three_dof):
        self.three_dof = three_dof
        self.name = "bicycle_3dof" if three_dof else "bicycle_1dof"
        dep = ["theta1_l", "theta2_l", "theta1_r", "theta2_r"]
        if three_dof:
            self.independent = ["theta3_l", "theta3_r", "theta4"]
            self.inputs = ["u_al", "u_ar", "u_hl", "u_hr", "u_kl", "u_kr"]
            self.params = dict(_BICYCLE_PARAMS, **_FOOT_PARAMS)
            self.presets = dict(_SEAT_PRESETS)
            self.presets["raised"] = dict(d=0.80)
            self.presets["raised_seat"] = dict(d=0.80)
            self.presets["physiological"] = dict(gamma1=70.0 * DEG, gamma2=140.0 * DEG)
            seed = dict(gamma1=15.0 * DEG, gamma2=240.0 * DEG)
            self.presets["seed_compatible"] = seed
            self.presets["seed-compatible"] = seed
        else:
            self.independent = ["theta4"]
            self.inputs = ["u_hl", "u_hr", "u_kl", "u_kr"]
            self.params = dict(_BICYCLE_PARAMS)
            self.presets = dict(_SEAT_PRESETS)
        self.coords = self.independent + dep

    def _leg(self, p, pedal, t3, t2, t1, side):
        """Bodies and loop-closure residual of one leg; pedal = pedal spindle point."""
        bodies = []
        if self.three_dof:
            A = pedal + p["l3"] * _e(t3)
            toe = pedal + p["l4"] * _e(t3 + sp.pi)
            bodies.append(Body("foot_heel_" + side, p["m3"], _cyl(p["m3"], p["r3"], p["l3"]),
                               (A + pedal) / 2, t3))
            bodies.append(Body("foot_toe_" + side, p["m4"], _cyl(p["m4"], p["r4"], p["l4"]),
                               (pedal + toe) / 2, t3))
        else:
            A = pedal
        K = A + p["l2"] * _e(t2)
        Hc = K + p["l1"] * _e(t1)
        bodies.append(Body("calf_" + side, p["m2"], _cyl(p["m2"], p["r2"], p["l2"]), (A + K) / 2, t2))
        bodies.append(Body("thigh_" + side, p["m1"], _cyl(p["m1"], p["r1"], p["l1"]), (K + Hc) / 2, t1))
        H = p["d"] * _e(p["xi"])
        return bodies, list(Hc - H)

    def build(self, q, qd, p):
        Q = dict(zip(self.coords, q))
        t4 = Q["theta4"]
        P_l = p["l5"] * _e(t4)
        P_r = p["l5"] * _e(t4 + sp.pi)
        I_arm = _cyl(p["m5"], p["r5"], p["l5"])
        bodies = [
            Body("crank_arm_l", p["m5"], I_arm, P_l / 2, t4),
            Body("crank_arm_r", p["m5"], I_arm, P_r / 2, t4),
            Body("flywheel", 0, p["J_f"], [0, 0], t4),
        ]
        b_l, c_l = self._leg(p, P_l, Q.get("theta3_l"), Q["theta2_l"], Q["theta1_l"], "l")
        b_r, c_r = self._leg(p, P_r, Q.get("theta3_r"), Q["theta2_r"], Q["theta1_r"], "r")
        bodies += b_l + b_r
        constraints = c_l + c_r
        knee_l = Q["theta1_l"] + sp.pi - Q["theta2_l"]
        knee_r = Q["theta1_r"] + sp.pi - Q["theta2_r"]
        angles = {"u_hl": Q["theta1_l"], "u_hr": Q["theta1_r"], "u_kl": knee_l, "u_kr": knee_r}
        if self.three_dof:
            angles["u_al"] = sp.pi - Q["theta2_l"] + Q["theta3_l"]
            angles["u_ar"] = sp.pi - Q["theta2_r"] + Q["theta3_r"]
        input_angles = [angles[n] for n in self.inputs]
        # u_D = c0 + c1 theta4' + c2 theta4'^2 (literal reading of the spec),
        # work-conjugate to -theta4.
        t4d = qd[self.coords.index("theta4")]
        u_D = p["c0"] + p["c1"] * t4d + p["c2"] * t4d ** 2
        passive = sp.zeros(len(self.coords), 1)
        passive[self.coords.index("theta4")] = -u_D
        return bodies, constraints, input_angles, passive

    def _ankles(self, model, qind, pvec):
        p = model.pdict(pvec)
        Q = dict(zip(self.independent, qind))
        t4 = Q["theta4"]
        out = {}
        for side, ang in (("l", t4), ("r", t4 + math.pi)):
            P = p["l5"] * np.array([math.cos(ang), math.sin(ang)])
            if self.three_dof:
                t3 = Q["theta3_" + side]
                P = P + p["l3"] * np.array([math.cos(t3), math.sin(t3)])
            out[side] = P
        H = p["d"] * np.array([math.cos(p["xi"]), math.sin(p["xi"])])
        return out, H

    def initial_guess(self, model, qind, pvec):
        # Closed form (two-circle intersection, knee to the left of ankle -> hip,
        # which is the spec's branch rule), then Newton polishes it.
        p = model.pdict(pvec)
        ankles, H = self._ankles(model, qind, pvec)
        Q = dict(zip(self.independent, qind))
        for side in ("l", "r"):
            A = ankles[side]
            K = circle_intersection_left(A, H, p["l2"], p["l1"])
            Q["theta2_" + side] = math.atan2(K[1] - A[1], K[0] - A[0])
            Q["theta1_" + side] = math.atan2(H[1] - K[1], H[0] - K[0])
        return np.array([Q[c] for c in self.coords])

    def branch_ok(self, model, q, pvec):
        Q = dict(zip(self.coords, q))
        for side in ("l", "r"):
            knee = (Q["theta1_" + side] + math.pi - Q["theta2_" + side]) % (2 * math.pi)
            if not (0.0 < knee < math.pi):
                return False, "knee angle (%s) = %.6g rad outside (0, pi)" % (side, knee)
        return True, ""

    def closes(self, model, qind, pvec, margin=0.0):
        p = model.pdict(pvec)
        ankles, H = self._ankles(model, qind, pvec)
        for A in ankles.values():
            dist = float(np.hypot(*(H - A)))
            if not (abs(p["l1"] - p["l2"]) + margin < dist < p["l1"] + p["l2"] - margin):
                return False
        return True

    def outputs(self, model, res):
        Q = dict(zip(self.coords, res["q"]))
        out = {}
        for side in ("l", "r"):
            out["knee_" + side] = Q["theta1_" + side] + math.pi - Q["theta2_" + side]
            out["knee_angle_" + side] = out["knee_" + side]
            if self.three_dof:
                out["phi_" + side] = math.pi - Q["theta2_" + side] + Q["theta3_" + side]
                out["ankle_angle_" + side] = out["phi_" + side]
        return out


# ---------------------------------------------------------------------------
# Derivation and numerics (shared by all models)
# ---------------------------------------------------------------------------
class RefModel:
    """Lambdified Lagrange equations of one ModelDef plus the numerics of spec section 6."""

    def __init__(self, mdef):
        self.mdef = mdef
        self.name = mdef.name
        self.coords = list(mdef.coords)
        self.independent = list(mdef.independent)
        self.inputs = list(mdef.inputs)
        self.param_names = list(mdef.params)
        self.param_defaults = np.array([mdef.params[k] for k in self.param_names], dtype=float)
        self.n = len(self.coords)
        self.ind = [self.coords.index(c) for c in self.independent]
        self.dep = [i for i in range(self.n) if i not in self.ind]
        self._derive()

    # -- symbolic ------------------------------------------------------------
    def _derive(self):
        n = self.n
        q = sp.Matrix(sp.symbols(["q_%s" % c for c in self.coords], real=True))
        qd = sp.Matrix(sp.symbols(["qd_%s" % c for c in self.coords], real=True))
        psyms = sp.symbols(["p_%s" % k for k in self.param_names], real=True)
        p = dict(zip(self.param_names, psyms))
        bodies, constraints, input_angles, passive = self.mdef.build(list(q), list(qd), p)
        g = p["g"]

        T = sp.Integer(0)
        V = sp.Integer(0)
        body_T, body_V = [], []
        for b in bodies:
            v = b.com.jacobian(q) * qd
            w = (sp.Matrix([b.angle]).jacobian(q) * qd)[0]
            Tb = (b.mass * (v.T * v)[0] + b.inertia * w ** 2) / 2
            Vb = b.mass * g * b.com[1]
            body_T.append(Tb)
            body_V.append(Vb)
            T += Tb
            V += Vb

        M = sp.hessian(T, qd)                       # dT/dq' = M q'  (T quadratic in q')
        momentum = M * qd
        F = (-momentum.jacobian(q) * qd + sp.Matrix([T]).jacobian(q).T
             - sp.Matrix([V]).jacobian(q).T + sp.Matrix(passive))
        Bm = sp.Matrix(input_angles).jacobian(q).T if input_angles else sp.zeros(n, 0)
        ncon = len(constraints)
        if ncon:
            Phi = sp.Matrix(constraints)
            Phi_q = Phi.jacobian(q)
            gamma = -(Phi_q * qd).jacobian(q) * qd
        else:
            Phi = sp.zeros(0, 1)
            Phi_q = sp.zeros(0, n)
            gamma = sp.zeros(0, 1)
        self.ncon = ncon

        args = [list(q), list(qd), list(psyms)]

        def lam(expr):
            return sp.lambdify(args, expr, modules="numpy", cse=True)

        self._M = lam(M)
        self._F = lam(F)
        self._B = lam(Bm)
        self._passive = lam(sp.Matrix(passive))
        self._T = lam(T)
        self._V = lam(V)
        self._body_T = lam(sp.Matrix(body_T))
        self._body_V = lam(sp.Matrix(body_V))
        if ncon:
            self._Phi = lam(Phi)
            self._Phi_q = lam(Phi_q)
            self._gamma = lam(gamma)
        # Kinematics alone, for the complex-step mass-matrix cross-check.
        self.body_names = [b.name for b in bodies]
        self._body_mass = lam(sp.Matrix([b.mass for b in bodies]))
        self._body_inertia = lam(sp.Matrix([b.inertia for b in bodies]))
        self._body_pose = lam(sp.Matrix([[b.com[0], b.com[1], b.angle] for b in bodies]))

    # -- parameters -------------------------------------------------------------
    def param_vector(self, overrides=None, preset=None):
        vals = dict(zip(self.param_names, self.param_defaults))
        if preset:
            if preset not in self.mdef.presets:
                raise KeyError("model %s has no preset %r (known: %s)"
                               % (self.name, preset, ", ".join(sorted(self.mdef.presets)) or "none"))
            vals.update(self.mdef.presets[preset])
        for k, v in (overrides or {}).items():
            if k not in vals:
                raise KeyError("model %s has no parameter %r" % (self.name, k))
            vals[k] = float(v)
        return np.array([vals[k] for k in self.param_names], dtype=float)

    def pdict(self, pvec):
        return dict(zip(self.param_names, (float(x) for x in pvec)))

    # -- numeric building blocks ------------------------------------------------
    def _z(self):
        return np.zeros(self.n)

    def M(self, q, pvec):
        return np.array(self._M(q, self._z(), pvec), dtype=float).reshape(self.n, self.n)

    def F(self, q, qd, pvec):
        return np.array(self._F(q, qd, pvec), dtype=float).reshape(self.n)

    def B(self, q, pvec):
        return np.array(self._B(q, self._z(), pvec), dtype=float).reshape(self.n, len(self.inputs))

    def passive(self, q, qd, pvec):
        return np.array(self._passive(q, qd, pvec), dtype=float).reshape(self.n)

    def Phi(self, q, pvec):
        if not self.ncon:
            return np.zeros(0)
        return np.array(self._Phi(q, self._z(), pvec), dtype=float).reshape(self.ncon)

    def Phi_q(self, q, pvec):
        if not self.ncon:
            return np.zeros((0, self.n))
        return np.array(self._Phi_q(q, self._z(), pvec), dtype=float).reshape(self.ncon, self.n)

    def gamma(self, q, qd, pvec):
        if not self.ncon:
            return np.zeros(0)
        return np.array(self._gamma(q, qd, pvec), dtype=float).reshape(self.ncon)

    def kinetic(self, q, qd, pvec):
        return float(self._T(q, qd, pvec))

    def potential(self, q, pvec):
        return float(self._V(q, self._z(), pvec))

    # -- constraint solution ------------------------------------------------------
    def newton(self, q0, pvec, tol=1e-14, max_iter=60):
        """Newton on the dependent coordinates, independent ones held fixed."""
        q = np.array(q0, dtype=float)
        if not self.ncon:
            return q
        res = np.inf
        for _ in range(max_iter):
            phi = self.Phi(q, pvec)
            res = np.max(np.abs(phi))
            J = self.Phi_q(q, pvec)[:, self.dep]
            step = np.linalg.solve(J, -phi)
            q[self.dep] += step
            if res <= tol and np.max(np.abs(step)) <= 1e-15:
                break
        res = np.max(np.abs(self.Phi(q, pvec)))
        if res > tol:
            raise RuntimeError("%s: Newton did not close the constraints (residual %.3g)"
                               % (self.name, res))
        return q

    def continuation(self, q_ref, qind_target, pvec, max_step):
        """Walk the independent coordinates from the reference configuration to the
        target in steps of at most max_step, Newton at each step, so that the branch
        of the reference configuration is kept."""
        q = self.newton(np.array(q_ref, dtype=float), pvec, tol=1e-12)
        start = q[self.ind].copy()
        target = np.array(qind_target, dtype=float)
        nsteps = max(1, int(math.ceil(np.max(np.abs(target - start)) / max_step)))
        prev = prev_prev = q
        for k in range(1, nsteps + 1):
            guess = prev.copy()
            guess[self.ind] = start + (target - start) * k / nsteps
            # First-order predictor from the last two points (zero on the first step).
            guess[self.dep] += prev[self.dep] - prev_prev[self.dep]
            prev_prev = prev
            prev = self.newton(guess, pvec, tol=1e-12 if k < nsteps else 1e-14)
        return prev

    def solve(self, qind, pvec, guess=None):
        """Full q from the independent coordinates (array in self.independent order).
        guess: a nearby full q (Newton from it); otherwise the model's own start."""
        qind = np.array(qind, dtype=float)
        if guess is None:
            q0 = self.mdef.initial_guess(self, qind, pvec)
        else:
            q0 = np.array(guess, dtype=float)
        q0[self.ind] = qind
        q = self.newton(q0, pvec)
        ok, why = self.mdef.branch_ok(self, q, pvec)
        if not ok:
            raise RuntimeError("%s: wrong branch: %s" % (self.name, why))
        return q

    def velocity_map(self, q, pvec):
        """N = [I; A] (rows in coordinate order), A = -Phi_dep^-1 Phi_ind."""
        N = np.zeros((self.n, len(self.ind)))
        N[self.ind, :] = np.eye(len(self.ind))
        if self.ncon:
            Jq = self.Phi_q(q, pvec)
            N[self.dep, :] = -np.linalg.solve(Jq[:, self.dep], Jq[:, self.ind])
        return N

    # -- the whole evaluation -------------------------------------------------------
    def evaluate_vectors(self, qind, qdind, u, pvec, guess=None):
        q = self.solve(qind, pvec, guess)
        return self.evaluate_at(q, qdind, u, pvec)

    def evaluate_at(self, q, qdind, u, pvec):
        n, nc = self.n, self.ncon
        u = np.array(u, dtype=float).reshape(len(self.inputs))
        N = self.velocity_map(q, pvec)
        qd = N @ np.array(qdind, dtype=float)
        M = self.M(q, pvec)
        F = self.F(q, qd, pvec)
        B = self.B(q, pvec)
        Jq = self.Phi_q(q, pvec)
        gam = self.gamma(q, qd, pvec)
        # Augmented system [[M, Phi_q^T], [Phi_q, 0]] [q''; -lambda] = [F + B u; gamma].
        aug = np.zeros((n + nc, n + nc))
        aug[:n, :n] = M
        aug[:n, n:] = Jq.T
        aug[n:, :n] = Jq
        sol = np.linalg.solve(aug, np.concatenate([F + B @ u, gam]))
        qdd = sol[:n]
        lam = -sol[n:]
        # Reduced equations (spec section 6).
        b = np.zeros(n)
        if nc:
            b[self.dep] = np.linalg.solve(Jq[:, self.dep], gam)
        Mr = N.T @ M @ N
        Fr = N.T @ (F - M @ b)
        Br = N.T @ B
        G = np.linalg.solve(Mr, Br)
        qdd_ind = np.linalg.solve(Mr, Fr + Br @ u)
        qdd_reduced = N @ qdd_ind + b
        T = self.kinetic(q, qd, pvec)
        V = self.potential(q, pvec)
        res = dict(q=q, qd=qd, qdd=qdd, qdd_reduced=qdd_reduced, lam=lam, N=N, b=b,
                   M=M, F=F, B=B, Phi_q=Jq, gamma=gam,
                   Mr=Mr, Fr=Fr, Br=Br, G=G, kinetic=T, potential=V, total=T + V,
                   constraint_residual=float(np.max(np.abs(self.Phi(q, pvec)))) if nc else 0.0,
                   params=self.pdict(pvec), pvec=pvec, u=u)
        res["outputs"] = self.mdef.outputs(self, res)
        return res

    def evaluate(self, q_ind, qd_ind, u=None, overrides=None, preset=None):
        """Dict-based front end: q_ind, qd_ind by independent-coordinate name,
        u by input name (omitted: 0), overrides by parameter name."""
        pvec = self.param_vector(overrides, preset)
        qind = [float(q_ind[c]) for c in self.independent]
        qdind = [float(qd_ind.get(c, 0.0)) for c in self.independent]
        uvec = [float((u or {}).get(k, 0.0)) for k in self.inputs]
        return self.evaluate_vectors(qind, qdind, uvec, pvec)

    # -- cross-check helper -------------------------------------------------------
    def mass_matrix_complex_step(self, q, pvec, h=1e-30):
        """M = sum m Jr^T Jr + I Jw^T Jw from complex-step Jacobians of the body
        poses: an evaluation of M that does not go through the symbolic Hessian."""
        n = self.n
        z = np.zeros(n)
        masses = np.array(self._body_mass(q, z, pvec), dtype=float).reshape(-1)
        inert = np.array(self._body_inertia(q, z, pvec), dtype=float).reshape(-1)
        nb = len(masses)
        jac = np.zeros((nb, 3, n))
        for j in range(n):
            qc = np.array(q, dtype=complex)
            qc[j] += 1j * h
            pose = np.array(self._body_pose(qc, z, pvec), dtype=complex).reshape(nb, 3)
            jac[:, :, j] = pose.imag / h
        M = np.zeros((n, n))
        for k in range(nb):
            Jr = jac[k, :2, :]
            Jw = jac[k, 2:3, :]
            M += masses[k] * Jr.T @ Jr + inert[k] * Jw.T @ Jw
        return M


def model_def(name):
    if name == "rowing_legs":
        return RowingLegs()
    if name == "four_bar":
        return FourBar()
    if name == "bicycle_1dof":
        return Bicycle(three_dof=False)
    if name == "bicycle_3dof":
        return Bicycle(three_dof=True)
    if name.startswith("pendulum_chain_"):
        n = int(name[len("pendulum_chain_"):])
        if n < 1:
            raise ValueError("pendulum_chain_N needs N >= 1")
        return PendulumChain(n)
    raise KeyError("unknown model %r" % name)


@lru_cache(maxsize=None)
def get_model(name):
    """Derive and lambdify once per model name."""
    return RefModel(model_def(name))


ALL_MODELS = ["rowing_legs", "four_bar", "pendulum_chain_1", "pendulum_chain_2",
              "pendulum_chain_10", "bicycle_1dof", "bicycle_3dof"]
