#!/usr/bin/python3
"""The table of bench/compare.sh: runs SymPy (bench/sympy_chain.py, each run
in its own process under a CPU-time limit), cross-checks SymPy's
accelerations with `biodyn eval` on pendulum_chain_10, and prints the ratios
against derive_bench, the compile times and simbody_bench (biodyn, Simbody and
MuJoCo; their JSON files in --out)."""
import argparse
import json
import os
import resource
import subprocess
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, here)
from sympy_chain import check_state  # noqa: E402

scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def run_sympy(method, n, cap, check):
    """One SymPy run; None when it hit the CPU cap."""
    def limit():
        resource.setrlimit(resource.RLIMIT_CPU, (cap, cap + 5))
    cmd = [sys.executable, os.path.join(here, "sympy_chain.py"), method, str(n)] + (["--check"] if check else [])
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, preexec_fn=limit, timeout=4 * cap)
    except subprocess.TimeoutExpired:
        return None
    if p.returncode != 0:
        if p.returncode < 0 or "CPU" in p.stderr:  # SIGXCPU / SIGKILL at the limit
            return None
        sys.exit(f"compare.py: sympy_chain.py {method} {n} failed: {p.stderr.strip().splitlines()[-1:]}")
    return json.loads(p.stdout)


def cross_check(biodyn, qdd_sympy, method):
    q, qd, u = check_state(10)
    fmt = lambda prefix, v: ",".join(f"{prefix}{i + 1}={x!r}" for i, x in enumerate(v))
    p = subprocess.run([biodyn, "eval", "pendulum_chain_10", "--q", fmt("q", q), "--qd", fmt("q", qd),
                        "--u", fmt("u", u), "--json"], capture_output=True, text=True, check=True)
    qdd = json.loads(p.stdout)["qdd"]
    err = max(abs(a - b) for a, b in zip(qdd, qdd_sympy)) / max(abs(a) for a in qdd)
    print(f"cross-check pendulum_chain_10, SymPy {method} against biodyn eval: "
          f"max |qdd difference| / max |qdd| = {err:.2g}")
    if not err <= 1e-9:
        sys.exit(f"compare.py: SymPy ({method}) and biodyn disagree on pendulum_chain_10 ({err:.3g} > 1e-9)")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--biodyn", required=True)
    ap.add_argument("--cap", type=int, default=600)
    ap.add_argument("--derive-n", type=int, nargs="+", default=[5, 10, 20, 40, 60])
    ap.add_argument("--sympy-n", type=int, nargs="*", default=[5, 10, 20, 40])
    a = ap.parse_args()

    derive = json.load(open(os.path.join(a.out, "derive.json")))
    ours = {}
    for b in derive["benchmarks"]:
        if b.get("run_type") == "iteration" and "jacobian" in b["name"]:
            ours[int(b["N"])] = dict(cpu=b["cpu_time"] * scale[b["time_unit"]], ops=b["ops_after_cse"])
    process = {r["N"]: r["wall_s"] for r in json.load(open(os.path.join(a.out, "gen_process.json")))}
    compiled = {r["N"]: r for r in json.load(open(os.path.join(a.out, "compile.json")))}

    sympy = {}
    with open(os.path.join(a.out, "sympy.jsonl"), "w") as log:
        for method in ("kane", "lagrange"):
            capped = False
            for n in a.sympy_n:
                # Beyond a capped size the run would be capped too; not rerun.
                r = None if capped else run_sympy(method, n, a.cap, check=(n == 10))
                capped = r is None
                sympy[(method, n)] = r
                log.write(json.dumps(r if r else {"method": method, "N": n, "capped_at_cpu_s": a.cap}) + "\n")
                log.flush()
                if r and "check_qdd" in r:
                    cross_check(a.biodyn, r["check_qdd"], method)
                print(f"sympy {method} N={n}: " + (f"{r['total_s']:.2f} s" if r else f"> {a.cap} s (capped)"),
                      flush=True)

    print()
    print("(i) derive + emit, pendulum_chain_N: CPU s per run (SymPy: equations of motion, then CSE + C code)")
    print(f"{'N':>3} {'biodyn':>8} {'gen proc':>8} {'g++ -O2':>8} {'MB':>5} {'Kane':>9} {'Lagrange':>9} "
          f"{'Kane/biodyn':>11} {'Lagr/biodyn':>11} {'ops biodyn':>10} {'ops Kane':>9}")
    for n in a.derive_n:
        o = ours.get(n)
        k, l = sympy.get(("kane", n)), sympy.get(("lagrange", n))
        run = n in a.sympy_n
        t = lambda r: (f"{r['total_s']:.3f}" if r else f">{a.cap}") if run else "-"
        ratio = lambda r: ((f"{r['total_s'] / o['cpu']:.0f}" if r else f">{a.cap / o['cpu']:.0f}") if o else "-") \
            if run else "-"
        c = compiled.get(n, {})
        print(f"{n:>3} {o['cpu'] if o else float('nan'):8.4f} {process.get(n, float('nan')):8.3f} "
              f"{c.get('cpu_s', float('nan')):8.2f} {c.get('peak_mb', 0):5} {t(k):>9} {t(l):>9} "
              f"{ratio(k):>11} {ratio(l):>11} {o['ops'] if o else 0:>10.0f} {k['ops_after_cse'] if k else '-':>9}")
    print("(biodyn: derive_bench CPU s, parse + derive + kernels + emit; gen proc: wall s of `biodyn-gen chain N` "
          "plus `biodyn-gen FILE`; g++ -O2: CPU s and peak MB of compiling the emitted .cpp; >X: the SymPy run hit "
          "the CPU cap X s; -: not run)")

    simbody = json.load(open(os.path.join(a.out, "simbody.json")))
    med = {}
    for b in simbody["benchmarks"]:
        if b.get("aggregate_name") == "median":
            _, who, n = b["run_name"].split("/")
            med[(who, int(n))] = b["cpu_time"] * scale[b["time_unit"]] * 1e9
    print()
    print("(iii) right-hand side qdd(q, qd, u), pendulum_chain_N: ns per evaluation (CPU, median of 5)")
    print(f"{'N':>3} {'biodyn':>10} {'Simbody':>10} {'MuJoCo':>10} {'Simbody/biodyn':>14} {'MuJoCo/biodyn':>13}")
    for n in sorted({n for _, n in med}):
        b, s, m = med.get(("biodyn", n)), med.get(("simbody", n)), med.get(("mujoco", n))
        print(f"{n:>3} {b:10.0f} {s:10.0f} {m:10.0f} {s / b:14.2f} {m / b:13.2f}")
    print("(all agree with biodyn before timing, see simbody_bench's output; Simbody: set Q, U, "
          "realize(Acceleration); MuJoCo: set qpos, qvel, mj_forward)")

    # The tables of docs/performance.md, for bench/update_docs.py.
    from update_docs import load_average, machine_line
    machine = machine_line(os.environ.get("BIODYN_BENCH_LOAD_START", "?"), load_average())
    fmt = lambda x: f"{x:.3g}"
    rows = [machine, "", "| N | biodyn [s] | g++ -O2 [s] | g++ [MB] | SymPy Kane [s] | SymPy Lagrange [s] | "
            "Kane / biodyn | Lagrange / biodyn |", "|---|---|---|---|---|---|---|---|"]
    for n in a.derive_n:
        o = ours.get(n)
        if not o:
            continue
        cells = []
        for method in ("kane", "lagrange"):
            r = sympy.get((method, n))
            if n not in a.sympy_n:
                cells.append(("-", "-"))
            else:
                cells.append((fmt(r["total_s"]), f"{r['total_s'] / o['cpu']:.0f}") if r else
                             (f"> {a.cap} (capped)", f"> {a.cap / o['cpu']:.0f}"))
        c = compiled.get(n, {})
        rows.append(f"| {n} | {o['cpu']:.3g} | {c.get('cpu_s', '-')} | {c.get('peak_mb', '-')} | {cells[0][0]} | "
                    f"{cells[1][0]} | {cells[0][1]} | {cells[1][1]} |")
    tables = os.path.join(here, "..", "results", "bench", "tables")
    os.makedirs(tables, exist_ok=True)
    open(os.path.join(tables, "compare_sympy.md"), "w").write("\n".join(rows) + "\n")
    rows = [machine, "", "| N | biodyn [ns] | Simbody [ns] | MuJoCo [ns] | Simbody / biodyn | MuJoCo / biodyn |",
            "|---|---|---|---|---|---|"]
    for n in sorted({n for _, n in med}):
        b, s, m = med.get(("biodyn", n)), med.get(("simbody", n)), med.get(("mujoco", n))
        rows.append(f"| {n} | {b:.0f} | {s:.0f} | {m:.0f} | {s / b:.2f} | {m / b:.2f} |")
    open(os.path.join(tables, "compare_simbody.md"), "w").write("\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
