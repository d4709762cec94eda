#!/usr/bin/python3
"""The Python module's costs (issue 16), printed as a Markdown table:

  1. one Model.eval call from Python against the same work timed in C++
     (Model._cpp_eval_seconds: the loop of what eval runs, in C++): the
     difference is the binding's overhead (target under 2 us);
  2. eval_many on 100,000 states against a Python loop over eval (target at
     least 50 times faster);
  3. a Python callable input's cost per right-hand side: a simulation with
     u(t, q, qd) against the same constant inputs given as an array.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py [--quick]
"""
import sys
import time

import numpy as np

import biodyn


def best(f, repeats=5):
    """The best of `repeats` timings of f() (s)."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    quick = "--quick" in sys.argv
    n_calls = 2000 if quick else 20000
    rows = ["| model | what | figure |", "|---|---|---|"]
    for name in ("pendulum_chain_1", "bicycle_1dof", "bicycle_3dof"):
        m = biodyn.Model(name)
        ni, nu = len(m.independent), len(m.inputs)
        q = np.array([c["reference"] for c in m.coordinates if c["independent"]]) + 0.1
        qd, u = np.full(ni, 0.5), np.full(nu, 1.0)
        m.eval(q=q, qd=qd, u=u)
        py = best(lambda: [m.eval(q=q, qd=qd, u=u) for _ in range(n_calls)]) / n_calls
        cpp = min(m._cpp_eval_seconds(q, qd, u, n_calls) for _ in range(5))
        rows.append(f"| {name} | eval from Python / in C++ / overhead | {py * 1e6:.2f} us / {cpp * 1e6:.2f} us / "
                    f"{(py - cpp) * 1e6:.2f} us |")
        d = {c: float(v) for c, v in zip(m.independent, q)}
        py_dict = best(lambda: [m.eval(q=d) for _ in range(n_calls)]) / n_calls
        rows.append(f"| {name} | eval with q as a dict (qd, u omitted) | {py_dict * 1e6:.2f} us |")

    m = biodyn.Model("bicycle_1dof")
    n = 20000 if quick else 100000
    Q = np.random.default_rng(1).uniform(0, 2 * np.pi, (n, 1))
    QD = np.full((n, 1), 2.0)
    many = best(lambda: m.eval_many(Q, QD), 3)
    loop = best(lambda: [m.eval(q=Q[k], qd=QD[k]) for k in range(n)], 1 if not quick else 2)
    rows.append(f"| bicycle_1dof | eval_many on {n} states / a Python loop over eval | {many * 1e3:.1f} ms / "
                f"{loop * 1e3:.0f} ms = {loop / many:.0f} times faster |")

    u0 = [5.0, -5.0, 5.0, -5.0]
    args = dict(t_end=2.0, qd0=[3.0], interval=0.0, max_step=1e-3)
    constant = m.simulate(inputs=u0, **args)
    t_constant = best(lambda: m.simulate(inputs=u0, **args), 3)
    t_callable = best(lambda: m.simulate(inputs=lambda t, q, qd: u0, **args), 3)
    called = m.simulate(inputs=lambda t, q, qd: u0, **args)
    assert called.rhs_evaluations == constant.rhs_evaluations
    per = (t_callable - t_constant) / called.rhs_evaluations
    rows.append(f"| bicycle_1dof | a Python callable input, per right-hand side ({called.rhs_evaluations} "
                f"evaluations; run {t_constant * 1e3:.0f} ms constant, {t_callable * 1e3:.0f} ms callable) | "
                f"{per * 1e6:.2f} us |")
    print("\n".join(rows))


if __name__ == "__main__":
    main()
