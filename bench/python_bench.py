#!/usr/bin/python3
"""The Python module's costs (issue 16), printed as a Markdown table:

  1. one Model.eval call from Python against the same work timed in C++
     (Model._cpp_eval_seconds: the loop of what eval runs, in C++): the
     difference is the binding's overhead (target under 2 us);
  2. eval_many on 100,000 states against a Python loop over eval (target at
     least 50 times faster);
  3. a Python callable input's cost per right-hand side: a simulation with
     u(t, q, qd) against the same constant inputs given as an array.

Every figure is CPU time (best of several runs). eval closes the loops by
continuation from the model's reference configuration (as `biodyn eval`),
which dominates a looped model's cost; pendulum_chain_N has no loops.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py [--quick]
"""
import sys
import time

import numpy as np

import biodyn


def best(f, repeats=5):
    """The best of `repeats` timings of f(), in CPU seconds of this process (the
    C++ side counts CPU time too: figures that hold on a loaded machine)."""
    times = []
    for _ in range(repeats):
        start = time.process_time()
        f()
        times.append(time.process_time() - start)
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

    for name in ("pendulum_chain_1", "pendulum_chain_10", "bicycle_1dof"):
        m = biodyn.Model(name)
        n = 20000 if quick else 100000
        ni = len(m.independent)
        Q = np.random.default_rng(1).uniform(0, 2 * np.pi, (n, ni))
        QD = np.full((n, ni), 2.0)
        many = best(lambda: m.eval_many(Q, QD), 3)
        loop = best(lambda: [m.eval(q=Q[k], qd=QD[k]) for k in range(n)], 1 if not quick else 2)
        rows.append(f"| {name} | eval_many on {n} states / a Python loop over eval | {many * 1e3:.1f} ms / "
                    f"{loop * 1e3:.0f} ms = {loop / many:.1f} times faster |")

    m = biodyn.Model("bicycle_1dof")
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
