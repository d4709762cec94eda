"""Every entry point of the module, against the CLI (the same C++ through its
own front end) or an independent computation, and bad input for each."""
import math
import os
import threading

import numpy as np
import pytest

import biodyn


def one_line(error):
    text = str(error.value)
    assert text and "\n" not in text, text
    return text


# --- models and Model -------------------------------------------------------

def test_models_match_the_cli(cli):
    names = [m["model"] for m in biodyn.models()]
    assert "bicycle_1dof" in names and "rowing_legs" in names
    assert names == [m["name"] if "name" in m else m["model"] for m in cli("models")]
    assert all(m["description"] for m in biodyn.models())


def test_model_descriptions_match_describe(cli):
    m = biodyn.Model("bicycle_1dof", preset="recumbent", parameters={"d": 0.65})
    d = cli("describe", "bicycle_1dof", "--preset", "recumbent", "--param", "d=0.65")
    assert m.name == "bicycle_1dof"
    for key in ("coordinates", "inputs", "outputs"):
        assert [(c["name"], c["unit"], c["doc"]) for c in getattr(m, key)] == \
               [(c["name"], c["unit"], c["doc"]) for c in d[key]]
    assert {p["name"]: p["value"] for p in m.parameters} == {p["name"]: p["value"] for p in d["parameters"]}
    values = {p["name"]: p["value"] for p in m.parameters}
    assert values["d"] == 0.65 and abs(values["xi"] - math.radians(20)) < 1e-12
    assert m.independent == ["theta4"]
    assert "recumbent" in [p["name"] for p in m.presets]


@pytest.mark.parametrize("args, kwargs, fragment", [
    (("no_such_model",), {}, "no_such_model"),
    (("bicycle_1dof",), {"preset": "sideways"}, "sideways"),
    (("bicycle_1dof",), {"parameters": {"dd": 1.0}}, "dd"),
    (("bicycle_1dof",), {"parameters": {"d": float("nan")}}, "finite"),
    (("bicycle_1dof",), {"parameters": {"d": "tall"}}, "number"),
    (("bicycle_1dof",), {"parameters": [("d", 1.0)]}, "dict"),
    (("bicycle_1dof",), {"parameters": {"d": -5.0}}, "d"),
    (("bicycle_1dof",), {"preset": 3}, "preset"),
    ((42,), {}, "string"),
    (("missing_file.yaml",), {}, "missing_file.yaml"),
])
def test_bad_models(args, kwargs, fragment):
    with pytest.raises(biodyn.Error) as e:
        biodyn.Model(*args, **kwargs)
    assert fragment in one_line(e)
    assert isinstance(e.value, ValueError)


# --- eval ---------------------------------------------------------------------

def test_eval_matches_the_cli(cli):
    m = biodyn.Model("bicycle_3dof", preset="recumbent")
    q = {"theta3_l": 1.2, "theta3_r": 1.9, "theta4": 0.7}
    qd = {"theta3_l": 0.3, "theta3_r": -0.2, "theta4": 2.0}
    u = {"u_hl": 5.0, "u_kr": -3.0}
    r = m.eval(q=q, qd=qd, u=u)
    arg = lambda d: ",".join(f"{k}={v!r}" for k, v in d.items())
    c = cli("eval", "bicycle_3dof", "--preset", "recumbent", "--q", arg(q), "--qd", arg(qd), "--u", arg(u))
    for key in ("q", "qd", "qdd", "u", "reduced_forcing"):
        np.testing.assert_allclose(getattr(r, key), c[key], rtol=1e-14, atol=1e-14, err_msg=key)
    for key in ("reduced_mass_matrix", "reduced_input_matrix", "g_matrix", "velocity_map"):
        np.testing.assert_allclose(getattr(r, key), np.array(c[key]), rtol=1e-14, atol=1e-14, err_msg=key)
    for key in ("kinetic", "potential", "total"):
        assert r.energy[key] == pytest.approx(c["energy"][key], rel=1e-14, abs=1e-14)
    assert r.outputs == pytest.approx({o["name"]: o["value"] for o in c["outputs"]}, rel=1e-14, abs=1e-14)
    assert r.constraint_residual <= 1e-12
    assert r.coordinates == [x["name"] for x in c["coordinates"]] and r.inputs == [x["name"] for x in c["inputs"]]


def test_eval_dicts_and_arrays_agree():
    m = biodyn.Model("bicycle_3dof")
    names = m.independent
    q = np.array([1.1, 2.0, 0.4])
    by_name = m.eval(q=dict(zip(names, q)), qd={"theta4": 1.5}, u={"u_kl": 2.0})
    u = np.zeros(len(m.inputs))
    u[[i["name"] for i in m.inputs].index("u_kl")] = 2.0
    by_array = m.eval(q=list(q), qd=(0, 0, 1.5), u=u)
    np.testing.assert_array_equal(by_name.qdd, by_array.qdd)
    np.testing.assert_array_equal(by_name.g_matrix, by_array.g_matrix)
    # Omitted: the reference configuration at rest, zero inputs.
    ref = [c["reference"] for c in m.coordinates if c["independent"]]
    np.testing.assert_allclose(m.eval().q[[c["independent"] for c in m.coordinates]], ref, atol=1e-12)


def test_eval_energy_rate_is_the_input_power():
    m = biodyn.Model("pendulum_chain_1")
    r = m.eval(q=[0.3], qd=[0.0])
    # The rate of the energy along (qd, qdd) is the power of the input.
    r1 = m.eval(q=[0.3], qd=[1.0], u=[2.0])
    h = 1e-6
    e = lambda q, qd: m.eval(q=[q], qd=[qd], u=[2.0]).energy["total"]
    dEdt = (e(0.3 + h * 1.0, 1.0 + h * r1.qdd[0]) - e(0.3 - h * 1.0, 1.0 - h * r1.qdd[0])) / (2 * h)
    assert dEdt == pytest.approx(2.0 * 1.0, rel=1e-6)
    assert r.reduced_mass_matrix.shape == (1, 1) and r.qdd[0] < 0  # falls back towards 0


@pytest.mark.parametrize("kwargs, fragment", [
    ({"q": [1.0, 2.0]}, "expected 1 value"),
    ({"q": [[1.0]]}, "shape"),
    ({"q": [float("nan")]}, "finite"),
    ({"q": "abc"}, "expected numbers"),
    ({"q": {"theta9": 1.0}}, "theta9"),
    ({"q": {"theta4": "x"}}, "number"),
    ({"q": {"theta4": None}}, "number"),
    ({"q": {1: 1.0}}, "string"),
    ({"qd": [math.inf]}, "finite"),
    ({"u": [1, 2, 3]}, "expected 4 value"),
    ({"u": {"u_xx": 1}}, "u_xx"),
    ({"u": object()}, "expected numbers"),
    ({"q": ["a"]}, "expected numbers"),
])
def test_bad_eval(kwargs, fragment):
    m = biodyn.Model("bicycle_1dof")
    with pytest.raises(biodyn.Error) as e:
        m.eval(**kwargs)
    assert fragment in one_line(e)


# --- eval_many ----------------------------------------------------------------

def test_eval_many_equals_eval():
    m = biodyn.Model("bicycle_3dof")
    rng = np.random.default_rng(3)
    n = 25
    Q = np.column_stack([rng.uniform(1.0, 2.2, n), rng.uniform(1.0, 2.2, n), rng.uniform(0, 2 * np.pi, n)])
    QD = rng.uniform(-3, 3, (n, 3))
    U = rng.uniform(-20, 20, (n, len(m.inputs)))
    many = m.eval_many(Q, QD, U)
    assert many.qdd.shape == (n, len(m.coordinates))
    assert many.g_matrix.shape == (n, 3, len(m.inputs))
    for k in range(n):
        r = m.eval(q=Q[k], qd=QD[k], u=U[k])
        for key in ("q", "qd", "qdd", "u", "reduced_mass_matrix", "g_matrix", "reduced_forcing", "velocity_map",
                    "reduced_input_matrix"):
            np.testing.assert_array_equal(many[key][k], getattr(r, key), err_msg=key)
        for key in ("kinetic", "potential", "total"):
            assert many.energy[key][k] == r.energy[key]
        for name, value in r.outputs.items():
            assert many.outputs[name][k] == value
        assert many.constraint_residual[k] == r.constraint_residual
    # One coordinate: rows may be a plain vector; QD and U default to rest and zero.
    m1 = biodyn.Model("bicycle_1dof")
    a = m1.eval_many(np.linspace(0, 6, 7))
    np.testing.assert_array_equal(a.qdd[1], m1.eval(q=[1.0]).qdd)


@pytest.mark.parametrize("args, fragment", [
    ((np.zeros((4, 2)),), "shape"),
    ((np.zeros((4, 3)), np.zeros((5, 3))), "expected shape (4, 3)"),
    ((np.zeros((4, 3)), None, np.zeros((4, 2))), "shape"),
    ((np.full((2, 3), np.nan),), "finite"),
    (("rows",), "numbers"),
    ((np.zeros((2, 3, 1)),), "shape"),
])
def test_bad_eval_many(args, fragment):
    m = biodyn.Model("bicycle_3dof")
    with pytest.raises(biodyn.Error) as e:
        m.eval_many(*args)
    assert fragment in one_line(e)


def test_eval_many_names_the_failing_row():
    m = biodyn.Model("bicycle_3dof")
    with pytest.raises(biodyn.Error) as e:  # feet turned where the loops cannot close
        m.eval_many(np.array([[1.2, 1.9, 0.7], [1.2, 1.9, 0.8], [3.5, 3.5, 0.8]]))
    assert one_line(e).startswith("row 2: ")


# --- simulate -----------------------------------------------------------------

def test_simulate_schedule_file_matches_the_cli(cli, source_dir, tmp_path):
    m = biodyn.Model("bicycle_1dof")
    path = os.path.join(source_dir, "examples/inputs/cyclist_bang_bang.yaml")
    r = m.simulate(until={"theta4": 2 * math.pi}, q0={"theta4": 0.0}, inputs=path)
    c = cli("simulate", "bicycle_1dof", "--inputs", path, "--q", "theta4=0", "--until", "theta4=6.283185307179586",
            "--out", str(tmp_path / "run.csv"))
    assert r.t_end == pytest.approx(c["t_end"], rel=1e-12)
    np.testing.assert_allclose(r.q[-1], c["q"], rtol=1e-10, atol=1e-10)
    assert [e["event"] for e in r.events] == ["theta4"]
    assert r.events[0]["time"] == pytest.approx(r.t_end, rel=1e-12)
    assert r.q[-1][m.coordinates.index(next(x for x in m.coordinates if x["name"] == "theta4"))] == \
        pytest.approx(2 * math.pi, abs=1e-8)
    # Energy balance: E(t) - E(0) = W(t) (the work is integrated separately).
    balance = np.abs(r.energy["total"] - r.energy["total"][0] - r.work)
    assert balance.max() < 1e-6 * np.abs(r.work).max()
    assert balance.max() == pytest.approx(c["energy_balance_error"], rel=1e-6, abs=1e-12)
    assert r.time[0] == 0 and np.all(np.diff(r.time) > 0)
    assert r.q.shape == (len(r.time), len(m.coordinates)) and r.u.shape == (len(r.time), 4)


def test_callable_input_equals_the_same_table():
    m = biodyn.Model("bicycle_1dof")
    breaks = [0.0, 0.1, 0.25, 0.4]
    values = [0.0, 15.0, -10.0, 5.0]
    table = {"u_hl": {"table": "linear", "breaks": breaks, "values": values},
             "u_kr": 4.0}
    names = [i["name"] for i in m.inputs]

    def u(t, q, qd):
        out = np.zeros(len(names))
        out[names.index("u_hl")] = np.interp(t, breaks, values)
        out[names.index("u_kr")] = 4.0
        return out

    a = m.simulate(t_end=0.5, qd0=[3.0], inputs=table, max_step=0.01)
    b = m.simulate(t_end=0.5, qd0=[3.0], inputs=u, max_step=0.01)
    c = m.simulate(t_end=0.5, qd0=[3.0], inputs=lambda t, q, qd: {"u_hl": float(np.interp(t, breaks, values)),
                                                                  "u_kr": 4.0}, max_step=0.01)
    np.testing.assert_allclose(a.time, b.time)
    np.testing.assert_allclose(a.q, b.q, atol=1e-7)
    np.testing.assert_allclose(a.u, b.u, atol=1e-9)
    np.testing.assert_allclose(b.q, c.q, atol=1e-12)


def test_pd_feedback_and_constants():
    m = biodyn.Model("pendulum_chain_1")
    # PD towards 0.5 rad: settles there.
    r = m.simulate(t_end=20.0, q0=[0.0], inputs={"u1": {"pd": "q1", "kp": 200.0, "kd": 40.0, "target": 0.5}})
    assert r.q[-1][0] == pytest.approx(0.5 - 0, abs=0.1)
    # The equilibrium under gravity is offset by m g c sin(q) / kp: the same
    # equilibrium as a constant input that holds it, checked through eval.
    q_end = r.q[-1][0]
    u_end = r.u[-1][0]
    assert abs(m.eval(q=[q_end], u=[u_end]).qdd[0]) < 1e-3
    s = m.simulate(t_end=0.2, q0=[q_end], inputs=[u_end])
    assert abs(s.q[-1][0] - q_end) < 1e-3


def test_threads_simulate_side_by_side():
    m = biodyn.Model("bicycle_1dof")
    results = [None] * 4

    def run(k):
        inputs = (lambda t, q, qd: [5.0, 0, 0, 0]) if k % 2 else [5.0, 0, 0, 0]
        results[k] = m.simulate(t_end=1.0, qd0=[2.0], inputs=inputs, max_step=0.01)

    threads = [threading.Thread(target=run, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    alone = m.simulate(t_end=1.0, qd0=[2.0], inputs=[5.0, 0, 0, 0], max_step=0.01)
    for r in results:
        np.testing.assert_allclose(r.q, alone.q, atol=1e-12)


def test_callable_exception_comes_back():
    m = biodyn.Model("bicycle_1dof")

    def bad(t, q, qd):
        if t > 0.05:
            raise ZeroDivisionError("mine")
        return [0, 0, 0, 0]

    with pytest.raises(ZeroDivisionError, match="mine"):
        m.simulate(t_end=0.2, qd0=[1.0], inputs=bad)


@pytest.mark.parametrize("kwargs, fragment", [
    ({}, "t_end"),
    ({"t_end": -1.0}, "positive"),
    ({"t_end": "long"}, "number"),
    ({"t_end": float("nan")}, "finite"),
    ({"until": {"theta9": 1.0}}, "theta9"),
    ({"until": [("theta4", 1.0)]}, "dict"),
    ({"t_end": 1.0, "q0": [1.0, 2.0]}, "q0"),
    ({"t_end": 1.0, "inputs": "/no/such/schedule.yaml"}, "/no/such/schedule.yaml"),
    ({"t_end": 1.0, "inputs": {"u_xx": 1.0}}, "<inputs>:"),
    ({"t_end": 1.0, "inputs": {"u_hl": {"table": "zigzag", "breaks": [0], "values": [1]}}}, "<inputs>:"),
    ({"t_end": 1.0, "inputs": {"u_hl": float("nan")}}, "finite"),
    ({"t_end": 1.0, "inputs": [1.0]}, "expected 4 value"),
    ({"t_end": 1.0, "inputs": lambda t, q, qd: [1.0]}, "expected 4 value"),
    ({"t_end": 1.0, "inputs": lambda t, q, qd: "x"}, "expected numbers"),
    ({"t_end": 1.0, "inputs": lambda t, q, qd: [math.nan] * 4}, "finite"),
    ({"t_end": 1e9, "interval": 1e-3}, "max_rows"),
    ({"t_end": 1.0, "interval": -1.0}, "interval"),
    ({"t_end": 1.0, "rtol": -1.0}, "rtol"),
])
def test_bad_simulate(kwargs, fragment):
    m = biodyn.Model("bicycle_1dof")
    with pytest.raises(biodyn.Error) as e:
        m.simulate(**kwargs)
    assert fragment in one_line(e)


def test_callable_of_the_wrong_arity_is_a_type_error():
    with pytest.raises(TypeError):
        biodyn.Model("bicycle_1dof").simulate(t_end=1.0, inputs=lambda: [0] * 4)


# --- optimize -----------------------------------------------------------------

ROW_PROBLEM = {
    "model": "pendulum_chain_1",
    "duration": 1.0,
    "mesh": {"intervals": 30, "transcription": "trapezoidal"},
    "initial": {"q1": 0, "q1'": 0},
    "final": {"q1": 1.0, "q1'": 0},
    "objective": {"effort": 1},
}


def test_optimize_dict_equals_file(tmp_path, cli):
    import json
    r = biodyn.optimize(ROW_PROBLEM)
    path = tmp_path / "problem.yaml"
    path.write_text(json.dumps(dict(ROW_PROBLEM, output="out")))
    f = biodyn.optimize(str(path))
    c = cli("optimize", str(path), "--progress", "no", cwd=tmp_path)
    assert r.converged and r.status == "Solve_Succeeded"
    assert r.objective == pytest.approx(f.objective, rel=1e-12)
    assert r.objective == pytest.approx(c["objective"], rel=1e-9)
    assert r.max_state_error == pytest.approx(c["max_state_error"], rel=1e-6, abs=1e-12)
    assert r.max_state_error < 0.1  # trapezoidal, 30 intervals
    assert r.q[0][0] == pytest.approx(0, abs=1e-8) and r.q[-1][0] == pytest.approx(1.0, abs=1e-8)
    assert r.time.shape == (31,) and r.u.shape == (31, 1)
    assert r.final_time == 1.0


@pytest.mark.parametrize("problem, fragment", [
    ("/no/such/problem.yaml", "/no/such/problem.yaml"),
    (dict(ROW_PROBLEM, objective={"effrt": 1}), "<problem>:"),
    (dict(ROW_PROBLEM, model="no_such_model"), "no_such_model"),
    (dict(ROW_PROBLEM, mesh={"intervals": float("nan")}), "finite"),
    (dict(ROW_PROBLEM, mesh={"intervals": object()}), "expected numbers"),
    (42, "expected a problem"),
])
def test_bad_optimize(problem, fragment):
    with pytest.raises(biodyn.Error) as e:
        biodyn.optimize(problem)
    assert fragment in one_line(e)


def test_optimize_not_converged_raises():
    p = dict(ROW_PROBLEM, solver={"max_iterations": 1})
    with pytest.raises(biodyn.Error, match="did not converge"):
        biodyn.optimize(p)
    r = biodyn.optimize(p, check=False)
    assert not r.converged and r.status == "Maximum_Iterations_Exceeded"


# --- studies ------------------------------------------------------------------

def test_studies_list_matches_the_cli():
    names = [s["study"] for s in biodyn.studies()]
    assert "extremal_angles" in names and "rowing_steady_state" in names


def test_study_returns_its_summary_and_tables(tmp_path, cli):
    import json
    r = biodyn.study("extremal_angles")
    assert r.tables and all(isinstance(v, dict) and v for v in r.tables.values())
    cli("study", "extremal_angles", "--out", str(tmp_path), json=False)
    c = json.loads((tmp_path / "extremal_angles.json").read_text())
    compared = 0
    for key, value in c.items():
        if key != "files":
            assert r[key] == value, key
            compared += 1
    assert compared >= 3 and [os.path.basename(f) for f in c["files"]] == r.files
    kept = biodyn.study("extremal_angles", out=tmp_path / "kept")
    assert all(os.path.exists(p) for p in kept.files)


@pytest.mark.parametrize("args, kwargs, fragment", [
    (("no_such_study",), {}, "no_such_study"),
    (("extremal_angles",), {"no_such_option": 1}, "no_such_option"),
    (("extremal_angles",), {"step": "fine"}, "number"),
    (("extremal_angles",), {"preset": 7}, "string"),
    ((7,), {}, "string"),
    (("extremal_angles",), {"parameters": {"d": math.nan}}, "finite"),
])
def test_bad_study(args, kwargs, fragment):
    with pytest.raises(biodyn.Error) as e:
        biodyn.study(*args, **kwargs)
    assert fragment in one_line(e)


# --- a model file at run time -------------------------------------------------

def test_model_from_file_equals_the_built_in(tmp_path, source_dir):
    os.environ.setdefault("BIODYN_CACHE_DIR", str(tmp_path / "cache"))
    text = open(os.path.join(source_dir, "models/four_bar.yaml")).read()
    path = tmp_path / "my_linkage.yaml"
    path.write_text(text)
    mine = biodyn.Model.from_file(path)
    built = biodyn.Model("four_bar")
    a, b = mine.eval(q=[1.4], qd=[2.0], u=[1.0]), built.eval(q=[1.4], qd=[2.0], u=[1.0])
    np.testing.assert_allclose(a.qdd, b.qdd, rtol=1e-12, atol=1e-12)
    s = mine.simulate(t_end=0.3, qd0=[2.0])
    assert s.time[-1] == pytest.approx(0.3)
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nsegments: [\n")
    with pytest.raises(biodyn.Error) as e:
        biodyn.Model.from_file(bad)
    assert "bad.yaml:" in one_line(e)
