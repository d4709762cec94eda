#!/usr/bin/env python3
"""Project the right-leg muscles of OpenSim's gait10dof18musc model (Delp et al.
1990 parameters, lumped) onto biodyn's planar segments; see docs/muscles.md.

usage: project_muscles.py GAIT10DOF18MUSC.osim

Prints, for each muscle, the OpenSim numbers (with their line in the .osim
file), the simplified planar path in OpenSim's segment frames, the moment arms
of the OpenSim path (with its conditional and moving points and the knee's
translation) against the simplified one over the pedaling range, and the
biodyn path entries scaled to bicycle_3dof and rowing_legs. Standard library
only (no numpy on the build machine).
"""
import math
import sys
import xml.etree.ElementTree as ET

MUSCLES = ["glut_max", "iliopsoas", "hamstrings", "bifemsh", "rect_fem", "vasti",
           "gastroc", "soleus", "tib_ant"]
HIP = (-0.0707, -0.0661)          # hip_r location in the pelvis (gait10dof18musc hip_r)
ANKLE = (0.0, -0.43)              # ankle_r location in the tibia
SUBTALAR = (-0.04877, -0.04195)   # calcn origin in the talus (weld)
MTP = (0.1788, -0.002)            # toes origin in the calcn (weld)


class Spline:
    """Natural cubic spline (OpenSim's SimmSpline is a cubic spline through the knots)."""
    def __init__(self, xs, ys):
        n = len(xs)
        self.x, self.y = xs, ys
        if n < 3:
            self.m = [0.0] * n
            return
        h = [xs[i + 1] - xs[i] for i in range(n - 1)]
        a = [0.0] * n; b = [1.0] * n; c = [0.0] * n; d = [0.0] * n
        for i in range(1, n - 1):
            a[i] = h[i - 1]; b[i] = 2 * (h[i - 1] + h[i]); c[i] = h[i]
            d[i] = 6 * ((ys[i + 1] - ys[i]) / h[i] - (ys[i] - ys[i - 1]) / h[i - 1])
        for i in range(1, n):
            w = a[i] / b[i - 1]; b[i] -= w * c[i - 1]; d[i] -= w * d[i - 1]
        m = [0.0] * n
        m[n - 1] = d[n - 1] / b[n - 1]
        for i in range(n - 2, -1, -1):
            m[i] = (d[i] - c[i] * m[i + 1]) / b[i]
        self.m = m

    def __call__(self, t):
        xs, ys, m = self.x, self.y, self.m
        if len(xs) == 1:
            return ys[0]
        i = max(0, min(len(xs) - 2, max(k for k in range(len(xs) - 1) if xs[k] <= t) if t >= xs[0] else 0))
        h = xs[i + 1] - xs[i]
        A = (xs[i + 1] - t) / h; B = (t - xs[i]) / h
        return A * ys[i] + B * ys[i + 1] + ((A ** 3 - A) * m[i] + (B ** 3 - B) * m[i + 1]) * h * h / 6


def rot(a, p):
    c, s = math.cos(a), math.sin(a)
    return (c * p[0] - s * p[1], s * p[0] + c * p[1])


def add(p, q):
    return (p[0] + q[0], p[1] + q[1])


def sub(p, q):
    return (p[0] - q[0], p[1] - q[1])


def norm(p):
    return math.hypot(p[0], p[1])


def nums(text):
    return [float(v) for v in text.split()]


def read(path):
    root = ET.parse(path).getroot()
    lines = open(path).read().split("\n")

    def line_of(tag_text, start):
        for i in range(start, len(lines)):
            if tag_text in lines[i]:
                return i + 1
        return None

    knee = {}
    for j in root.iter("CustomJoint"):
        if j.get("name") == "knee_r":
            for ta in j.iter("TransformAxis"):
                sp = ta.find("SimmSpline")
                if ta.get("name") in ("translation1", "translation2") and sp is None:
                    sp = ta.find(".//SimmSpline")
                if sp is not None:
                    knee[ta.get("name")] = Spline(nums(sp.find("x").text), nums(sp.find("y").text))
    muscles = {}
    for m in root.iter("Millard2012EquilibriumMuscle"):
        name = m.get("name")
        if not name.endswith("_r") or name[:-2] not in MUSCLES:
            continue
        start = line_of('name="%s"' % name, 0)
        rec = {"line": start}
        for k in ("max_isometric_force", "optimal_fiber_length", "tendon_slack_length",
                  "pennation_angle_at_optimal", "max_contraction_velocity"):
            rec[k] = (float(m.find(k).text), line_of("<%s>" % k, start))
        pts = []
        for pp in m.find(".//PathPointSet/objects"):
            body = pp.find("socket_parent_frame").text.strip().split("/")[-1]
            entry = {"tag": pp.tag, "name": pp.get("name"), "body": body,
                     "line": line_of('name="%s"' % pp.get("name"), start)}
            if pp.tag == "MovingPathPoint":
                entry["fx"] = Spline(nums(pp.find("x_location/SimmSpline/x").text), nums(pp.find("x_location/SimmSpline/y").text))
                entry["fy"] = Spline(nums(pp.find("y_location/SimmSpline/x").text), nums(pp.find("y_location/SimmSpline/y").text))
            else:
                entry["loc"] = tuple(nums(pp.find("location").text)[:2])
            if pp.tag == "ConditionalPathPoint":
                entry["range"] = nums(pp.find("range").text)
                entry["coord"] = pp.find("socket_coordinate").text.strip().split("/")[-1]
            pts.append(entry)
        rec["points"] = pts
        muscles[name[:-2]] = rec
    return knee, muscles


def frames(knee, h, k, a, translate=True):
    """Origins and angles of femur, tibia, talus(=calcn orientation) in the pelvis frame."""
    tib = (knee["translation1"](k), knee["translation2"](k)) if translate else KNEE0
    fem_o, fem_a = HIP, h
    tib_o = add(HIP, rot(h, tib)); tib_a = h + k
    tal_o = add(tib_o, rot(tib_a, ANKLE)); tal_a = tib_a + a
    return {"pelvis": ((0.0, 0.0), 0.0), "femur_r": (fem_o, fem_a), "tibia_r": (tib_o, tib_a),
            "talus_r": (tal_o, tal_a), "calcn_r": (add(tal_o, rot(tal_a, SUBTALAR)), tal_a)}


def length(path, fr, k, h):
    pts = []
    for e in path:
        if e["tag"] == "ConditionalPathPoint":
            c = {"knee_angle_r": k, "hip_flexion_r": h}[e["coord"]]
            if not (e["range"][0] <= c <= e["range"][1]):
                continue
        loc = e["loc"] if "loc" in e else (e["fx"](k), e["fy"](k))
        o, ang = fr[e["body"]]
        pts.append(add(o, rot(ang, loc)))
    return sum(norm(sub(pts[i + 1], pts[i])) for i in range(len(pts) - 1))


def moment_arms(knee, path, h, k, a, translate):
    eps = 1e-6
    def L(hh, kk, aa):
        return length(path, frames(knee, hh, kk, aa, translate), kk, hh)
    return tuple(-(L(*[x + eps * (i == j) for j, x in enumerate((h, k, a))]) -
                   L(*[x - eps * (i == j) for j, x in enumerate((h, k, a))])) / (2 * eps) for i in range(3))


# The planar paths biodyn uses. Conditional points are dropped; a moving point,
# and the points named in FITS, are replaced by a fixed point in their body,
# fitted by least squares to the OpenSim moment arm about JOINT over the
# pedaling and rowing range (hip flexion 60 deg, knee flexion 20..120 deg).
# DROP lists fixed points left out (the iliopsoas' pelvic-brim point P2, whose
# segment to the lesser trochanter P4 shrinks to 3 mm and turns the muscle
# into an extensor at 99 deg of hip flexion: pedaling reaches 110 deg).
FITS = {"vasti": "vas_int_r-P4", "rect_fem": "rect_fem_r-P3", "hamstrings": "bifemlh_r-P2",
        "bifemsh": "bifemsh_r-P2", "gastroc": "med_gas_r-P2"}
DROP = {"iliopsoas": ["psoas_r-P2"], "gastroc": ["med_gas_r-P1"]}
# Conditional points kept at all angles: the gastrocnemius' posterior-condyle
# point P2 (active in OpenSim for knee flexion below 45 deg), fitted, becomes
# its origin (P1, 1 cm from it on the same femur, is dropped: the straight
# line from P1 to the calcaneus passes in front of the knee beyond 100 deg).
KEEP = {"gastroc": ["med_gas_r-P2"]}


def simplified(name, rec, fit=None):
    out = []
    for e in rec["points"]:
        if (e["tag"] == "ConditionalPathPoint" and e["name"] not in KEEP.get(name, [])) or e["name"] in DROP.get(name, []):
            continue
        if FITS.get(name) == e["name"]:
            out.append({"tag": "PathPoint", "name": e["name"] + " (fitted)", "body": e["body"], "loc": fit})
        else:
            out.append(e)
    return out


def fit_point(knee, name, rec, hip, knees):
    """Least-squares fixed point (FITS[name]), within 2 cm of the OpenSim point
    (a moving point: its place at 60 deg of knee flexion), matching the OpenSim
    knee moment arm (moving and conditional points, knee translation) over the
    knee angles."""
    ref = [moment_arms(knee, rec["points"], hip, k, 0.0, True)[1] for k in knees]
    def err(p):
        path = simplified(name, rec, p)
        return sum((moment_arms(knee, path, hip, k, 0.0, False)[1] - r) ** 2 for k, r in zip(knees, ref))
    e = [x for x in rec["points"] if x["name"] == FITS[name]][0]
    p0 = e["loc"] if "loc" in e else (e["fx"](-60 * math.pi / 180), e["fy"](-60 * math.pi / 180))
    best = None
    for i in range(-6, 7):
        for j in range(-6, 7):
            q = (p0[0] + 0.0025 * i, p0[1] + 0.0025 * j)
            v = err(q)
            if best is None or v < best[0]:
                best = (v, q)
    e0, p = best
    step = 0.0025
    while step > 1e-5:
        moved = False
        for dx, dy in ((step, 0), (-step, 0), (0, step), (0, -step)):
            q = (p[0] + dx, p[1] + dy); v = err(q)
            if v < e0 and max(abs(q[0] - p0[0]), abs(q[1] - p0[1])) <= 0.02:
                p, e0, moved = q, v, True
        if not moved:
            step /= 2
    return (round(p[0], 4), round(p[1], 4)), math.sqrt(e0 / len(knees))


KNEE0 = None


# --- biodyn's planar segments -------------------------------------------------
# OpenSim's sagittal plane (X anterior, Y up) seen from the left is biodyn's
# world with anterior = -x: a vector (X, Y) becomes (-X, Y). Each biodyn
# segment frame has its x axis along a line of the OpenSim body (AXIS, from the
# biodyn point FROM) and y 90 deg counter-clockwise from it.
def refl(v):
    return (-v[0], v[1])


def rot90(v):
    return (-v[1], v[0])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1]


def body_axis():
    mtp = add(SUBTALAR, MTP)
    return {"femur_r": (-KNEE0[0], -KNEE0[1]), "tibia_r": (-ANKLE[0], -ANKLE[1]),
            "talus_r": (-mtp[0], -mtp[1])}


def local(body, p):
    """Offset [a, b] (unscaled) of OpenSim point p of body in the biodyn frame
    whose origin is the body's proximal joint (hip, knee, ankle)."""
    if body == "calcn_r":
        body, p = "talus_r", add(p, SUBTALAR)
    u = body_axis()[body]
    uw = refl(u); n = norm(uw); uw = (uw[0] / n, uw[1] / n)
    vw = refl(p)
    return (dot(vw, uw), dot(vw, rot90(uw)))


def pelvis_offset(p):
    """Pelvis point relative to the hip centre, reflected (world, tilt 0), unscaled."""
    return refl(sub(p, HIP))


def check_mapping(knee, muscles, fits):
    """With unit scales the biodyn formulas must reproduce the OpenSim points
    (pin knee) exactly at any pose: a test of the frames above."""
    worst = 0.0
    for (h, k, a, tilt) in ((0.3, -0.5, 0.1, 0.2), (1.2, -1.7, -0.3, 0.35), (0.7, -0.2, 0.25, -0.5)):
        fr = frames(knee, h, k, a, False)
        def world(body, p):
            o, ang = fr[body]
            q = sub(add(o, rot(ang, p)), HIP)           # pelvis frame, relative to the hip
            return rot(tilt, refl(q))
        Kw = world("tibia_r", (0, 0)); Aw = world("talus_r", (0, 0)); Hw = (0.0, 0.0)
        Mw = world("calcn_r", MTP)
        th1 = math.atan2(Hw[1] - Kw[1], Hw[0] - Kw[0]); th2 = math.atan2(Kw[1] - Aw[1], Kw[0] - Aw[0])
        th3 = math.atan2(Aw[1] - Mw[1], Aw[0] - Mw[0])
        seg = {"femur_r": (Hw, th1), "tibia_r": (Kw, th2), "talus_r": (Aw, th3), "calcn_r": (Aw, th3)}
        for n, rec in muscles.items():
            for e in simplified(n, rec, fits[n][0] if n in fits else None):
                if e["body"] == "pelvis":
                    b = rot(tilt, pelvis_offset(e["loc"]))
                else:
                    o, ang = seg[e["body"]]
                    b = add(o, rot(ang, local(e["body"], e["loc"])))
                worst = max(worst, norm(sub(b, world(e["body"], e["loc"]))))
    return worst


def fmt(x):
    return ("%.4f" % x).rstrip("0").rstrip(".") if abs(x) >= 5e-5 else "0"


def angles_of(knee, h, k, a, tilt):
    """biodyn's absolute angles (thigh knee->hip, calf ankle->knee, foot theta3)
    of the OpenSim pose (hip flexion h, knee angle k, ankle angle a, pelvis tilt)."""
    fr = frames(knee, h, k, a, False)
    def world(body, p):
        o, ang = fr[body]
        return rot(tilt, refl(sub(add(o, rot(ang, p)), HIP)))
    K = world("tibia_r", (0, 0)); A = world("talus_r", (0, 0)); M = world("calcn_r", MTP)
    return (math.atan2(-K[1], -K[0]), math.atan2(K[1] - A[1], K[0] - A[0]), math.atan2(A[1] - M[1], A[0] - M[0]))


def e(a):
    return (math.cos(a), math.sin(a))


def scl(c, v):
    return (c * v[0], c * v[1])


def path_points(n, path, H, th, tilt, lens, scales):
    """World points of a simplified path for a leg with hip H, angles th
    (thigh, calf, foot) and segment lengths lens = (l1, l2)."""
    K = sub(H, scl(lens[0], e(th[0]))); A = sub(K, scl(lens[1], e(th[1])))
    seg = {"femur_r": (H, th[0]), "tibia_r": (K, th[1]), "calcn_r": (A, th[2])}
    pts = []
    for q in path:
        if q["body"] == "pelvis":
            pts.append(add(H, rot(tilt, scl(scales["pelvis"], pelvis_offset(q["loc"])))))
        else:
            o, ang = seg[q["body"]]
            sc = scales["talus_r" if q["body"] == "calcn_r" else q["body"]]
            pts.append(add(o, rot(ang, scl(sc, local(q["body"], q["loc"])))))
    return pts


def plen(pts):
    return sum(norm(sub(pts[i + 1], pts[i])) for i in range(len(pts) - 1))


def fibre(rec, L, ratio):
    lopt = rec["optimal_fiber_length"][0] * ratio; lts = rec["tendon_slack_length"][0] * ratio
    alpha = rec["pennation_angle_at_optimal"][0]
    return math.hypot(L - lts, lopt * math.sin(alpha)) / lopt if L > lts else float("nan")


def two_link(A, H, l1, l2):
    """Knee K with |K - A| = l2, |H - K| = l1, knee to the left of A -> H."""
    d = sub(H, A); r = norm(d)
    x = (l2 * l2 - l1 * l1 + r * r) / (2 * r); y = math.sqrt(max(0.0, l2 * l2 - x * x))
    u = (d[0] / r, d[1] / r)
    return add(A, add(scl(x, u), scl(y, rot90(u))))


DOCS = {"glut_max": "gluteus maximus", "iliopsoas": "iliacus and psoas", "hamstrings": "biarticular hamstrings (semimembranosus, semitendinosus, biceps femoris long head)",
        "bifemsh": "biceps femoris short head", "rect_fem": "rectus femoris", "vasti": "vastus lateralis, medialis and intermedius",
        "gastroc": "gastrocnemius (medial and lateral)", "soleus": "soleus", "tib_ant": "tibialis anterior"}


def lin(base, terms):
    out = base
    for c, f in terms:
        out += " %s %s*%s" % ("-" if c < 0 else "+", fmt(abs(c)), f)
    return out


def emit(which, muscles, fits, models):
    """The points: and muscles: YAML of bicycle_3dof_muscles (cyclist) or rowing_legs_muscles (rower)."""
    mdl = models[which]
    sc = mdl["scales"]
    if which == "cyclist":
        legs = [("l", "left"), ("r", "right")]
        seg = lambda side: {"femur_r": ("thigh_" + side, "H_" + side), "tibia_r": ("calf_" + side, "K_" + side), "calcn_r": ("heel_" + side, "A_" + side)}
        hip = "H"
    else:
        legs = [("", "both legs lumped")]
        seg = lambda side: {"femur_r": ("thigh", "hip"), "tibia_r": ("shank", "knee")}
        hip = "hip"
    print("  # pelvis points (gait10dof18musc pelvis frame, relative to the hip centre, scaled %.4f, turned by pelvis_tilt)" % sc["pelvis"])
    for n in mdl["muscles"]:
        path = simplified(n, muscles[n], fits[n][0] if n in fits else None)
        for i, q in enumerate(path):
            if q["body"] != "pelvis":
                continue
            o = scl(sc["pelvis"], pelvis_offset(q["loc"]))
            x = lin(hip + ".x", [(o[0], "cos(pelvis_tilt)"), (-o[1], "sin(pelvis_tilt)")])
            y = lin(hip + ".y", [(o[0], "sin(pelvis_tilt)"), (o[1], "cos(pelvis_tilt)")])
            print("  pelvis_%s_%d: [%s, %s]   # %s" % (
                n, i + 1, x, y, q["name"]))
    print("\nmuscles:")
    for side, sidedoc in legs:
        for n in mdl["muscles"]:
            rec = muscles[n]
            path = simplified(n, rec, fits[n][0] if n in fits else None)
            r = mdl["ratio"][n]
            print("  %s%s:" % (n, "_" + side if side else ""))
            print("    doc: %s, %s (gait10dof18musc %s_r, line %d)" % (DOCS[n], sidedoc, n, rec["line"]))
            print("    path:")
            for i, q in enumerate(path):
                if q["body"] == "pelvis":
                    print("      - pelvis_%s_%d" % (n, i + 1))
                else:
                    sg, frm = seg(side)[q["body"]]
                    a, b = local(q["body"], q["loc"])
                    k = sc["talus_r" if q["body"] == "calcn_r" else q["body"]]
                    if which == "rower" and q["body"] == "femur_r":
                        a, b = b, -a       # the rower's thigh axis x is 90 deg counter-clockwise from knee -> hip
                    print("      - {segment: %s, from: %s, at: [%s, %s]}   # %s" % (sg, frm, fmt(k * a), fmt(k * b), q["name"]))
            print("    max_isometric_force: %s" % fmt(rec["max_isometric_force"][0] * mdl["fmax"]))
            print("    optimal_fiber_length: %s" % fmt(rec["optimal_fiber_length"][0] * r))
            print("    tendon_slack_length: %s" % fmt(rec["tendon_slack_length"][0] * r))
            print("    pennation_angle: %s deg" % fmt(math.degrees(rec["pennation_angle_at_optimal"][0])))
            print("    max_contraction_velocity: %s" % fmt(rec["max_contraction_velocity"][0]))
            print("    activation_time: 0.015")
            print("    deactivation_time: 0.060")


REF = (60.0, -60.0, 0.0)    # reference pose for lengths: hip 60, knee flexion 60, ankle 0 deg


def main():
    global KNEE0
    args = sys.argv[1:]
    knee, muscles = read(args[0])
    KNEE0 = (knee["translation1"](0.0), knee["translation2"](0.0))
    deg = math.pi / 180
    report = "--yaml" not in args
    def say(*a):
        if report:
            print(*a)
    say("knee centre in the femur at full extension: (%.5f, %.5f), |HK| = %.5f" % (KNEE0[0], KNEE0[1], norm(KNEE0)))
    mtp = add(SUBTALAR, MTP)
    say("MTP in the talus: (%.5f, %.5f), |A MTP| = %.5f, slope %.2f deg" % (mtp[0], mtp[1], norm(mtp), math.degrees(math.atan2(-mtp[1], mtp[0]))))
    # pedaling and rowing knee flexion 22.5..117.5 deg (off the 45 deg switch of
    # the gastrocnemius conditional point, where the OpenSim length jumps)
    knees = [-(22.5 + 5 * i) * deg for i in range(20)]
    fits = {}
    for q in FITS:
        fits[q] = fit_point(knee, q, muscles[q], 60 * deg, knees)
        say("%s: %s fitted to %.4f %.4f, rms knee moment-arm error %.2f cm" % (q, FITS[q], fits[q][0][0], fits[q][0][1], 100 * fits[q][1]))
    say("mapping check (unit scales, worst point error): %.2e m" % check_mapping(knee, muscles, fits))
    models = {
        "cyclist": {"lens": (0.40, 0.45), "tilt": 20 * deg, "fmax": 1.0,
                    "scales": {"femur_r": 0.40 / norm(KNEE0), "pelvis": 0.40 / norm(KNEE0), "tibia_r": 0.45 / 0.43, "talus_r": 0.21 / norm(mtp)},
                    "muscles": MUSCLES},
        "rower": {"lens": (0.432, 0.421), "tilt": -30 * deg, "fmax": 2.0,
                  "scales": {"femur_r": 0.432 / norm(KNEE0), "pelvis": 0.432 / norm(KNEE0), "tibia_r": 0.421 / 0.43, "talus_r": 1.0},
                  "muscles": ["glut_max", "iliopsoas", "hamstrings", "bifemsh", "rect_fem", "vasti"]},
    }
    for name, mdl in models.items():
        say("\n== %s: scales %s" % (name, {k: round(v, 4) for k, v in mdl["scales"].items()}))
        th_ref = angles_of(knee, REF[0] * deg, REF[1] * deg, REF[2] * deg, 0.0)
        mdl["ratio"] = {}
        for n in mdl["muscles"]:
            rec = muscles[n]
            path = simplified(n, rec, fits[n][0] if n in fits else None)
            L_os = length(rec["points"], frames(knee, REF[0] * deg, REF[1] * deg, REF[2] * deg, True), REF[1] * deg, REF[0] * deg)
            L_bd = plen(path_points(n, path, (0.0, 0.0), th_ref, 0.0, mdl["lens"], mdl["scales"]))
            mdl["ratio"][n] = L_bd / L_os
            say("  %-10s L_MT(ref) OpenSim %.4f, biodyn %.4f, ratio %.4f: l_opt %.4f, l_ts %.4f" % (
                n, L_os, L_bd, L_bd / L_os, rec["optimal_fiber_length"][0] * L_bd / L_os, rec["tendon_slack_length"][0] * L_bd / L_os))
    # pedaling: normalised fibre length (rigid tendon) over a revolution, foot angles 25..65 deg
    cy = models["cyclist"]
    for dseat in (0.6, 0.8):
        H = (dseat * math.cos(85 * deg), dseat * math.sin(85 * deg))
        say("\n== pedaling (d = %.2f, xi = 85 deg, pelvis tilt 20 deg, foot angle theta3 25..65 deg): l_M / l_opt range, hip and knee flexion, phi" % dseat)
        rng = {n: [9, -9] for n in MUSCLES}; hipr = [999, -999]; kneer = [999, -999]; phir = [999, -999]
        for th3d in (25, 35, 45, 55, 65):
            for t in range(0, 360, 10):
                B = scl(0.17, e(t * deg)); A = add(B, scl(0.21, e(th3d * deg)))
                if norm(sub(H, A)) >= 0.85:
                    continue
                K = two_link(A, H, 0.40, 0.45)
                th1 = math.atan2(H[1] - K[1], H[0] - K[0]); th2 = math.atan2(K[1] - A[1], K[0] - A[0])
                # hip flexion relative to the tilted pelvis: from the pelvis' down axis to hip->knee, toward -x
                down = rot(cy["tilt"], (0, -1)); hk = sub(K, H)
                hip = -math.degrees(math.atan2(down[0] * hk[1] - down[1] * hk[0], dot(down, hk)))
                kf = 180 - math.degrees((th1 + math.pi - th2) % (2 * math.pi))
                phi = math.degrees(math.pi - th2 + th3d * deg) % 360
                if not (70 <= phi <= 140):
                    continue
                hipr = [min(hipr[0], hip), max(hipr[1], hip)]
                kneer = [min(kneer[0], kf), max(kneer[1], kf)]
                phir = [min(phir[0], phi), max(phir[1], phi)]
                for n in MUSCLES:
                    rec = muscles[n]
                    path = simplified(n, rec, fits[n][0] if n in fits else None)
                    f = fibre(rec, plen(path_points(n, path, H, (th1, th2, th3d * deg), cy["tilt"], cy["lens"], cy["scales"])), cy["ratio"][n])
                    rng[n] = [min(rng[n][0], f), max(rng[n][1], f)]
        say("  (poses with phi in [70, 140] deg) hip flexion %.1f..%.1f deg, knee flexion %.1f..%.1f deg, phi %.1f..%.1f deg" % (*hipr, *kneer, *phir))
        for n in MUSCLES:
            say("  %-10s l_M/l_opt %.3f .. %.3f" % (n, *rng[n]))
    # rowing: catch (q1 = 66.6 deg) to the finish (knee 164 deg)
    ro = models["rower"]
    say("\n== rowing (pelvis tilt %.0f deg): l_M / l_opt, hip flexion from catch to finish" % math.degrees(ro["tilt"]))
    L1, L2 = 0.421, 0.432
    rr = {n: [9, -9] for n in ro["muscles"]}; hipr = [999, -999]
    for i in range(0, 101):
        q1 = (66.6 - i * (66.6 - 0.0) / 100) * deg
        q2 = math.acos(L1 * math.sin(q1) / L2)
        kneeang = math.degrees(math.pi / 2 + q2 - q1)
        if kneeang > 164.0:
            break
        Kp = scl(L1, e(q1)); Hp = add(Kp, scl(L2, (math.sin(q2), -math.cos(q2))))
        th1 = math.atan2(Hp[1] - Kp[1], Hp[0] - Kp[0]); th2 = q1
        down = rot(ro["tilt"], (0, -1)); hk = sub(Kp, Hp)
        hip = -math.degrees(math.atan2(down[0] * hk[1] - down[1] * hk[0], dot(down, hk)))
        hipr = [min(hipr[0], hip), max(hipr[1], hip)]
        for n in ro["muscles"]:
            rec = muscles[n]
            path = simplified(n, rec, fits[n][0] if n in fits else None)
            f = fibre(rec, plen(path_points(n, path, Hp, (th1, th2, 0.0), ro["tilt"], ro["lens"], ro["scales"])), ro["ratio"][n])
            rr[n] = [min(rr[n][0], f), max(rr[n][1], f)]
    say("  hip flexion %.1f..%.1f deg (q1 down to %.1f deg)" % (hipr[0], hipr[1], math.degrees(q1)))
    for n in ro["muscles"]:
        say("  %-10s l_M/l_opt %.3f .. %.3f" % (n, *rr[n]))
    if "--yaml" in args:
        emit(args[args.index("--yaml") + 1], muscles, fits, models)
    if report:
        for n in MUSCLES:
            rec = muscles[n]
            print("\n%s (line %d)" % (n, rec["line"]))
            for k in ("max_isometric_force", "optimal_fiber_length", "tendon_slack_length", "pennation_angle_at_optimal", "max_contraction_velocity"):
                print("  %s = %.6g (line %d)" % (k, rec[k][0], rec[k][1]))
            for q in rec["points"]:
                print("  %s %s %s %s (line %d)%s" % (q["tag"], q["name"], q["body"], q.get("loc", "moving"), q["line"],
                      " range %s %s" % (q["coord"], q["range"]) if "range" in q else ""))
            path = simplified(n, rec, fits[n][0] if n in fits else None)
            print("  moment arms [cm] hip/knee/ankle, OpenSim path vs simplified planar path:")
            for (h, k, a) in ((30, -30, 0), (60, -60, 0), (90, -90, 0), (110, -110, 0), (60, -100, 10), (40, -40, -20), (0, 0, 0)):
                r0 = moment_arms(knee, rec["points"], h * deg, k * deg, a * deg, True)
                r1 = moment_arms(knee, path, h * deg, k * deg, a * deg, False)
                print("    hip %4d knee %4d ankle %4d:  %6.2f %6.2f %6.2f   |  %6.2f %6.2f %6.2f" % (h, k, a, *[100 * v for v in r0], *[100 * v for v in r1]))
    return muscles, fits, models


if __name__ == "__main__":
    main()
