#!/usr/bin/env python3
"""The output vocabulary (docs/outputs.md), walked over real outputs.

Runs every command of biodyn (part `commands`: models, describe, eval,
simulate, optimize, sweep, sweep --merge, studies, the demo
examples/rowing_sweep) or every study (part `studies`: `biodyn study NAME
--json`, with quick options where a study has them) into a temporary folder
and checks each JSON document (stdout and every file written) and each CSV:

  - no key ends in a unit (`_s`, `_deg`, `_Nm`, `_N_m`, `_rad`, `_J`, `_W`,
    ... ; names of model quantities, which the model file chose, excepted);
  - every non-integer number has a unit: an entry of the top-level `units`
    object (its dotted path, array indices left out, `*` for any name), a
    list of units as long as its array, or the `unit` of the object it is
    in; integers are counts, indices or statuses and need none;
  - unit strings are SI as docs/outputs.md writes them (s, rad, m, N, J, W,
    kg, 1 and their products, quotients and powers; never deg);
  - `model` and `study` are strings; `files` is a list of paths, each a
    file that exists, a summary JSON last in its own list; `coordinates`,
    `inputs`, `parameters`, `outputs` are lists of objects with `name` and
    `unit`; no `csv`/`sto`/`plot` keys holding paths;
  - no NaN, infinity or null;
  - every CSV header cell of a column with a number is `name [unit]` with
    an SI unit; text columns (status, error, kind) have bare names; no nan
    or inf cells.

Prints one line per problem, `OUTPUT: problem`, and a summary per command
or study; exits 1 when anything fails.
"""
import argparse
import csv
import json
import math
import os
import re
import subprocess
import sys
import tempfile

FORBIDDEN_SUFFIXES = [
    "_s", "_ms", "_sec", "_secs", "_seconds", "_deg", "_degs", "_degrees", "_rad", "_rads", "_radians",
    "_Nm", "_N_m", "_N", "_J", "_W", "_kg", "_m", "_mm", "_cm", "_Hz", "_per_s", "_rad_per_s", "_m_per_s",
    "_deg_per_s", "_Nms", "_percent", "_pct", "_kgm2",
]
UNIT_TOKENS = {"s", "rad", "m", "N", "J", "W", "kg", "1"}
QUANTITY_LISTS = ("coordinates", "inputs", "parameters", "outputs")
OLD_FILE_KEYS = ("csv", "sto", "plot", "png", "json_file", "summary_file")


def unit_ok(unit):
    """An SI unit string as docs/outputs.md writes them."""
    if not isinstance(unit, str) or not unit.strip():
        return False
    for token in re.split(r"[ /()^]+", unit):
        if token and not token.isdigit() and token not in UNIT_TOKENS:
            return False
    return True


class Checker:
    def __init__(self, exempt_names):
        self.exempt = set(exempt_names)
        self.problems = []  # (output, problem)

    def fail(self, where, why):
        if (where, why) not in self.problems:  # once per output, not per element
            self.problems.append((where, why))

    # --- JSON -----------------------------------------------------------
    def json_text(self, text, where, summary_path=None):
        bad = []

        def constant(name):
            bad.append(name)
            return 0.0

        try:
            doc = json.loads(text, parse_constant=constant)
        except ValueError as e:
            self.fail(where, f"not JSON ({e})")
            return None
        for b in bad:
            self.fail(where, f"{b} in the JSON")
        self.json_doc(doc, where, summary_path)
        return doc

    def json_doc(self, doc, where, summary_path=None):
        docs = doc if isinstance(doc, list) else [doc]
        for d in docs:
            if isinstance(d, dict):
                self.one_document(d, where, summary_path)
            else:
                self.fail(where, f"a document of type {type(d).__name__}, expected an object or a list of objects")

    def one_document(self, doc, where, summary_path):
        units = doc.get("units", {})
        if not isinstance(units, dict):
            self.fail(where, "'units' is not an object")
            units = {}
        for key, unit in units.items():
            self.key_name(key, where, "units key")
            for u in flatten(unit):
                if not unit_ok(u):
                    self.fail(where, f"units['{key}'] = {u!r} is not an SI unit string")
        self.walk(doc, [], doc, units, where, top=True)
        if "files" in doc:
            files = doc["files"]
            if not isinstance(files, list) or not all(isinstance(f, str) for f in files):
                self.fail(where, "'files' is not a list of paths")
            else:
                for f in files:
                    if not os.path.exists(f):
                        self.fail(where, f"'files' lists {f}, which does not exist")
                if summary_path and (not files or os.path.realpath(files[-1]) != os.path.realpath(summary_path)):
                    self.fail(where, "'files' does not end with the summary itself")

    def key_name(self, key, where, what="key"):
        last = key.split(".")[-1]
        if last in self.exempt:
            return
        for suffix in FORBIDDEN_SUFFIXES:
            if last.endswith(suffix) and len(last) > len(suffix):
                self.fail(where, f"{what} '{key}' ends in a unit ('{suffix}')")
                return

    def walk(self, value, path, doc, units, where, top=False, parent=None):
        dotted = ".".join(p for p in path if not isinstance(p, int))
        if value is None:
            self.fail(where, f"null at '{dotted or '.'}'")
        elif isinstance(value, dict):
            for k, v in value.items():
                if top and k == "units":
                    continue
                if not isinstance(k, str):
                    continue
                if k in OLD_FILE_KEYS and isinstance(v, str):
                    self.fail(where, f"'{'.'.join(map(str, path + [k]))}' holds a path: files go in 'files'")
                self.key_name(k, where)
                self.shape(k, v, where, ".".join(map(str, path + [k])))
                self.walk(v, path + [k], doc, units, where, parent=value)
        elif isinstance(value, list):
            for i, v in enumerate(value):
                self.walk(v, path + [i], doc, units, where, parent=parent)
        elif isinstance(value, bool) or isinstance(value, str):
            pass
        elif isinstance(value, int):
            pass  # a count, an index or a status
        elif isinstance(value, float):
            if not math.isfinite(value):
                self.fail(where, f"non-finite number at '{dotted}'")
            if not self.has_unit(path, units, parent):
                self.fail(where, f"'{dotted}' (a number) has no entry in 'units'")

    def has_unit(self, path, units, parent):
        names = [p for p in path if not isinstance(p, int)]
        indices = [p for p in path if isinstance(p, int)]
        if isinstance(parent, dict) and isinstance(parent.get("unit"), str):
            return True
        for key, unit in units.items():
            parts = key.split(".")
            if len(parts) != len(names) or not all(a == b or a == "*" for a, b in zip(parts, names)):
                continue
            u = unit
            for i in indices:
                if isinstance(u, list):
                    if i >= len(u):
                        return False
                    u = u[i]
            return isinstance(u, str)
        return False

    def shape(self, key, value, where, dotted):
        if key in ("model", "study") and "." not in dotted and not isinstance(value, str):
            self.fail(where, f"'{dotted}' is not a string (the {key}'s name)")
        if key in QUANTITY_LISTS and isinstance(value, list):
            for item in value:
                if not (isinstance(item, dict) and isinstance(item.get("name"), str) and isinstance(item.get("unit"), str)):
                    self.fail(where, f"'{dotted}' is not a list of objects with 'name' and 'unit'")
                    break
        elif key in QUANTITY_LISTS and "." not in dotted:
            self.fail(where, f"'{dotted}' is not a list of {{name, unit}} objects")
        if key == "status" and not isinstance(value, str):
            self.fail(where, f"'{dotted}' is not a word")

    # --- CSV --------------------------------------------------------------
    def csv_file(self, path, where):
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        if not rows:
            self.fail(where, "empty CSV")
            return
        header, body = rows[0], rows[1:]
        for c, cell in enumerate(header):
            column = [r[c] for r in body if c < len(r)]
            numeric = False
            for v in column:
                if v.strip().lower() in ("nan", "inf", "-inf", "+inf", "infinity", "-infinity", "null"):
                    self.fail(where, f"column '{cell}' holds {v!r}")
                try:
                    float(v)
                    numeric = True
                except ValueError:
                    pass
            m = re.fullmatch(r"(.+) \[(.+)\]", cell)
            if m:
                self.key_name(m.group(1), where, "column")
                if not unit_ok(m.group(2)):
                    self.fail(where, f"column '{cell}': '{m.group(2)}' is not an SI unit string")
            else:
                self.key_name(cell, where, "column")
                if numeric:
                    self.fail(where, f"column '{cell}' (numbers) has no [unit] in its header")


def flatten(unit):
    if isinstance(unit, list):
        for u in unit:
            yield from flatten(u)
    else:
        yield unit


def run(argv, where, checker, cwd, expect_json=True, expect_status=(0,)):
    p = subprocess.run(argv, cwd=cwd, capture_output=True, text=True)
    if p.returncode not in expect_status:
        checker.fail(where, f"exit {p.returncode}: {p.stderr.strip().splitlines()[-1:] or ''}")
        return None
    if expect_json:
        return checker.json_text(p.stdout, where + " (stdout)")
    return p.stdout


def check_files(folder, where, checker, seen):
    for root, _, names in os.walk(folder):
        for n in sorted(names):
            path = os.path.join(root, n)
            if path in seen:
                continue
            seen.add(path)
            rel = os.path.relpath(path, folder)
            label = f"{where}: {rel}"
            if n.endswith(".json"):
                if n == "sweep.json" or re.search(r"(^|/)points/\d+\.json$", rel):
                    # The sweep's records (for resuming and merging); the
                    # point's summary inside is the command's JSON.
                    with open(path) as f:
                        record = json.load(f)
                    if "summary" in record:
                        checker.json_doc(record["summary"], label + " summary")
                    continue
                with open(path) as f:
                    checker.json_text(f.read(), label, summary_path=path)
            elif n.endswith(".csv"):
                checker.csv_file(path, label)


def model_names(biodyn):
    """Names of model quantities (chosen by the model files, exempt from the suffix rule)."""
    names = set()
    models = json.loads(subprocess.run([biodyn, "models", "--json"], capture_output=True, text=True).stdout)
    for m in models:
        d = json.loads(subprocess.run([biodyn, "describe", m["model"], "--json"], capture_output=True, text=True).stdout)
        for k in ("coordinates", "inputs", "parameters", "outputs", "segments"):
            names.update(x["name"] for x in d.get(k, []))
        names.update(d.get("presets", []))
    return names


def commands(args, checker, tmp):
    b = args.biodyn
    src = args.source
    results = {}

    def step(name, fn):
        before = len(checker.problems)
        fn()
        results[name] = checker.problems[before:]

    seen = set()

    def out(name):
        d = os.path.join(tmp, name)
        os.makedirs(d, exist_ok=True)
        return d

    step("models", lambda: run([b, "models", "--json"], "models --json", checker, tmp))
    step("studies", lambda: run([b, "studies", "--json"], "studies --json", checker, tmp))
    for m in ("four_bar", "rowing_legs", "bicycle_3dof"):
        step(f"describe {m}", lambda m=m: run([b, "describe", m, "--json"], f"describe {m}", checker, tmp))
        step(f"eval {m}", lambda m=m: run([b, "eval", m, "--json"], f"eval {m}", checker, tmp))

    def simulate():
        d = out("simulate")
        run([b, "simulate", "rowing_legs", "--t-end", "0.3", "--until", "knee_angle=179", "--degrees",
             "--out", f"{d}/rowing.csv", "--json"], "simulate rowing_legs", checker, tmp)
        run([b, "simulate", "bicycle_3dof", "--t-end", "0.05", "--out", f"{d}/bicycle.csv", "--animation",
             f"{d}/bicycle.gif", "--json"], "simulate bicycle_3dof", checker, tmp)
        check_files(d, "simulate", checker, seen)

    step("simulate", simulate)

    def optimize():
        d = out("optimize")
        run([b, "optimize", f"{src}/models/problems/bicycle_1dof_min_time.yaml", "--intervals", "20",
             "--out", f"{d}/min_time", "--progress", "no", "--json"], "optimize", checker, tmp)
        check_files(d, "optimize", checker, seen)

    step("optimize", optimize)

    def sweep():
        d = out("sweep")
        with open(f"{d}/coast.yaml", "w") as f:
            f.write("simulate: bicycle_1dof\ndegrees: true\nfixed:\n  t_end: 0.2\n"
                    "grid:\n  xi: [20, 40]\n  q.theta4: [0, 10]\n"
                    "columns: [t_end, q.0, qd.0, energy_final, steps]\n")
        run([b, "sweep", f"{d}/coast.yaml", "--out", f"{d}/run", "--jobs", "1"], "sweep", checker, tmp,
            expect_json=False)
        run([b, "sweep", f"{d}/coast.yaml", "--out", f"{d}/shard", "--jobs", "1", "--shard", "1/2"], "sweep --shard",
            checker, tmp, expect_json=False)
        run([b, "sweep", f"{d}/coast.yaml", "--out", f"{d}/shard", "--jobs", "1", "--shard", "2/2"], "sweep --shard",
            checker, tmp, expect_json=False)
        run([b, "sweep", "--merge", f"{d}/shard", "--out", f"{d}/merged.csv"], "sweep --merge", checker, tmp,
            expect_json=False)
        check_files(d, "sweep", checker, seen)
        with open(f"{d}/run/table.csv") as f1, open(f"{d}/merged.csv") as f2:
            if f1.read() != f2.read():
                checker.fail("sweep --merge", "the merged table differs from the unsharded one")

    step("sweep", sweep)

    def demo():
        d = out("demo")
        run([args.demo, d], "rowing_sweep (demo)", checker, tmp, expect_json=False)
        check_files(d, "demo", checker, seen)

    if args.demo:
        step("demo", demo)
    return results


# Quick options per study (the defaults of the long ones take minutes).
QUICK = {
    "ankle_feedback_learning": ["--set", "rows=1"],
    "ankle_g_contours": ["--set", "step=30,delta_step=50"],
    "equilibria": ["--set", "step=20"],
    "extremal_angles": ["--set", "steps=360"],
    "feedback_linearization": ["--set", "steps=200,ankle_step=10"],
    "foot_range": ["--set", "step=20"],
    "g_rank": ["--set", "theta4_starts=2,theta3_starts=2,range_starts=2,map_step=0"],
    "learning": ["--set", "starts=2"],
    "crew_timing": ["--set", "samples=600"],
}


def studies(args, checker, tmp):
    b = args.biodyn
    listed = json.loads(subprocess.run([b, "studies", "--json"], capture_output=True, text=True).stdout)
    results = {}
    seen = set()
    for s in listed:
        name = s["study"]
        if args.only and name not in args.only:
            continue
        d = os.path.join(tmp, "studies", name)
        os.makedirs(d, exist_ok=True)
        before = len(checker.problems)
        run([b, "study", name, "--json", "--out", d] + QUICK.get(name, []), f"study {name}", checker, tmp)
        check_files(d, f"study {name}", checker, seen)
        results[name] = checker.problems[before:]
    return results


def self_test(tmp):
    """The checker flags each kind of violation (so a pass means something)."""
    bad = {
        '{"time_s": 1.5, "units": {"time_s": "s"}}': "ends in a unit",
        '{"time": 1.5}': "has no entry in 'units'",
        '{"time": 1.5, "units": {"time": "deg"}}': "not an SI unit string",
        '{"q": [1.5, 2.5], "units": {"q": ["rad"]}}': "has no entry in 'units'",
        '{"x": NaN, "units": {"x": "m"}}': "NaN",
        '{"x": null}': "null",
        '{"model": 3}': "not a string",
        '{"coordinates": ["q1"]}': "name' and 'unit'",
        '{"csv": "a.csv"}': "files go in 'files'",
        '{"files": ["/nonexistent/x.csv"]}': "does not exist",
    }
    good = '{"model": "m", "t_end": 1.0, "steps": 3, "q": [1.0, 2.0], "coordinates": [{"name": "q1", "unit": "rad", ' \
           '"reference": 0.5}], "e": {"a": {"k": 1.0}}, "units": {"t_end": "s", "q": ["rad", "m"], "e.*.k": "N m/(rad/s^2)"}}'
    failures = []
    for text, expected in bad.items():
        c = Checker(set())
        c.json_text(text, "self-test")
        if not any(expected in why for _, why in c.problems):
            failures.append(f"self-test: {text} was not flagged ({expected})")
    c = Checker(set())
    c.json_text(good, "self-test")
    failures += [f"self-test: a good document flagged: {why}" for _, why in c.problems]
    path = os.path.join(tmp, "self_test.csv")
    for text, expected in {"t,x [m]\n0,1\n": "no [unit]", "t [s],x [deg]\n0,1\n": "not an SI unit",
                           "t [s],x [m]\n0,nan\n": "holds", "t [s],status\n0,ok\n": None}.items():
        with open(path, "w") as f:
            f.write(text)
        c = Checker(set())
        c.csv_file(path, "self-test")
        if expected is None and c.problems:
            failures.append(f"self-test: a good CSV flagged: {c.problems}")
        if expected and not any(expected in why for _, why in c.problems):
            failures.append(f"self-test: CSV {text!r} was not flagged ({expected})")
    return failures


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--biodyn", required=True)
    ap.add_argument("--source", required=True, help="the source tree (models/problems)")
    ap.add_argument("--demo", help="examples/rowing_sweep")
    ap.add_argument("--part", choices=["commands", "studies"], default="commands")
    ap.add_argument("--only", nargs="*", help="studies to run (default: all)")
    ap.add_argument("--keep", help="write into this folder and keep it")
    args = ap.parse_args()
    args.biodyn, args.source = os.path.abspath(args.biodyn), os.path.abspath(args.source)
    if args.demo:
        args.demo = os.path.abspath(args.demo)
    checker = Checker(model_names(args.biodyn))
    with tempfile.TemporaryDirectory() as tmp:
        tmp = args.keep or tmp
        os.makedirs(tmp, exist_ok=True)
        for failure in self_test(tmp):
            checker.fail("check_vocabulary.py", failure)
        results = (commands if args.part == "commands" else studies)(args, checker, tmp)
    for where, why in checker.problems:
        print(f"{where}: {why}")
    print(f"\n{args.part}: {sum(1 for v in results.values() if not v)} of {len(results)} follow docs/outputs.md")
    for name, found in results.items():
        first = f" ({len(found)} problems; first: {found[0][0]}: {found[0][1]})" if found else ""
        print(f"  {'ok  ' if not found else 'FAIL'} {name}{first}")
    return 1 if checker.problems else 0


if __name__ == "__main__":
    sys.exit(main())
