"""biodyn from Python: models, evaluation, simulation, optimal control and studies.

    import biodyn
    biodyn.models()                                  # [{'model': ..., 'description': ...}]
    m = biodyn.Model("bicycle_1dof", preset="recumbent", parameters={"d": 0.65})
    m = biodyn.Model.from_file("my_arm.yaml")        # generated, compiled and cached at run time
    r = m.eval(q={"theta4": 1.0}, qd=[2.0], u={"u_hl": 5})
    r.qdd, r.g_matrix, r.energy["total"], r.outputs
    many = m.eval_many(Q, QD, U)                     # rows of states, the loop in C++
    run = m.simulate(t_end=1.0, qd0=[8.0], inputs=lambda t, q, qd: [0, 0, 5, 5])
    sol = biodyn.optimize("models/problems/bicycle_1dof_min_time.yaml")
    res = biodyn.study("extremal_angles")

All values are SI (rad, m, s, N m, J). Vectors in "model order" are the
independent coordinates (q, qd of eval and simulate) and the inputs (u);
results give the full coordinates (Model.coordinates). Errors are
biodyn.Error (a ValueError) with the one-line messages of the CLI.
"""

import csv as _csv
import json as _json
import os as _os
import tempfile as _tempfile

import numpy as _np

from ._biodyn import Error, EvalResult, models, studies
from ._biodyn import Model as _Model
from ._biodyn import _optimize, _run_study

__all__ = ["Error", "EvalResult", "Model", "Result", "models", "optimize", "studies", "study"]


class Result(dict):
    """A result: a dict whose keys are also attributes (r.q is r["q"])."""

    def __getattr__(self, key):
        try:
            return self[key]
        except KeyError:
            raise AttributeError(key) from None

    def __dir__(self):
        return list(self.keys()) + dir(dict)

    def __repr__(self):
        return "<biodyn.Result " + ", ".join(self.keys()) + ">"


def _plain(value):
    """NumPy arrays and scalars in a dict, as JSON (which is YAML) writes them."""
    if isinstance(value, _np.ndarray):
        return value.tolist()
    if isinstance(value, _np.generic):
        return value.item()
    if isinstance(value, _os.PathLike):
        return _os.fspath(value)
    raise Error(f"expected numbers (or strings, lists, dicts), got {type(value).__name__}")


class _AsFile:
    """A dict written as a YAML (JSON) file in a temporary folder, read by the
    same reader as a file, so its errors are the same; the temporary path in a
    message reads as <what>."""

    def __init__(self, data, what):
        self.data, self.what = data, what

    def __enter__(self):
        self.dir = _tempfile.TemporaryDirectory(prefix="biodyn-")
        self.path = _os.path.join(self.dir.name, "input.yaml")
        try:
            text = _json.dumps(self.data, indent=1, default=_plain, allow_nan=False)
        except Error:
            self.dir.cleanup()
            raise
        except ValueError as e:  # NaN or infinity
            self.dir.cleanup()
            raise Error(f"{self.what}: expected finite numbers ({e})") from None
        with open(self.path, "w") as f:
            f.write(text + "\n")
        return self.path

    def __exit__(self, kind, error, traceback):
        self.dir.cleanup()
        if isinstance(error, Error) and self.path in str(error):
            raise Error(str(error).replace(self.path, "<" + self.what + ">")) from None
        return False


def _absolute(path):
    """A relative model-file path in a dict is taken from the current folder."""
    if isinstance(path, (str, _os.PathLike)):
        p = _os.fspath(path)
        if (p.endswith((".yaml", ".yml")) or "/" in p) and not _os.path.isabs(p):
            return _os.path.abspath(p)
    return path


class Model(_Model):
    __doc__ = _Model.__doc__

    @classmethod
    def from_file(cls, path, preset=None, parameters=None):
        """The model of a model file (YAML): generated and compiled on first use,
        then loaded from the cache ($BIODYN_CACHE_DIR, ~/.cache/biodyn)."""
        p = _os.fspath(path) if isinstance(path, _os.PathLike) else path
        if not isinstance(p, str):
            raise Error(f"from_file: expected a path, got {type(path).__name__}")
        if not p.endswith((".yaml", ".yml")) and "/" not in p:
            p = "./" + p  # a file, never a built-in name
        return cls(p, preset=preset, parameters=parameters)

    def eval_many(self, Q, QD=None, U=None):
        """eval over rows: Q, QD (N, ni) and U (N, nu) (or (N,) when ni or nu is 1;
        omitted: at rest, zero inputs). Returns a Result of arrays with a leading
        axis of N: q, qd, qdd, u, reduced_mass_matrix, reduced_forcing,
        reduced_input_matrix, g_matrix, velocity_map, energy {kinetic, potential,
        total}, outputs {name: array}, constraint_residual. The loop runs in C++
        without the GIL."""
        return Result(self._eval_many(Q, QD, U))

    def simulate(self, t_end=None, until=None, q0=None, qd0=None, inputs=None, interval=0.01, rtol=1e-8,
                 atol=1e-10, max_step=0.0, max_rows=1e6):
        """Integrates (CVODE) to t_end (s) or until a coordinate or output reaches
        a value (until={"theta4": 7.85}, terminal; without t_end, 10 s at most).

        q0, qd0: the independent coordinates and rates (dict or array; omitted:
        the reference configuration, at rest). inputs: constants (an array in
        model order), a schedule file (a path, docs/simulation.md), the same
        structure as a dict ({"u_hl": {"table": "steps", "breaks": [...],
        "values": [...]}, "u_kl": {"pd": "theta4", "kp": 10}, ...}, or
        {"inputs": ..., "degrees": true}), or a callable u(t, q, qd) of the full
        coordinates and rates returning nu numbers or a dict by input name.

        Returns a Result: time, q, qd, qdd (rows x nq), u, energy {kinetic,
        potential, total}, work, outputs {name: array}, constraint_residual, the
        fired events [{event, time}], t_end (the time reached), steps,
        rhs_evaluations. Rows every `interval` s (0: every step). The GIL is
        released during the integration (a callable takes it for each call)."""
        if isinstance(inputs, dict):
            schedule = inputs if "inputs" in inputs else {"inputs": inputs}
            with _AsFile(schedule, "inputs") as path:
                return Result(self._simulate(t_end, until, q0, qd0, path, interval, rtol, atol, max_step, max_rows))
        return Result(self._simulate(t_end, until, q0, qd0, inputs, interval, rtol, atol, max_step, max_rows))


def optimize(problem, intervals=None, check=True):
    """Solves an optimal-control problem (docs/optimal-control.md): a problem file's
    path or the same structure as a dict. Returns a Result: status, converged,
    objective, final_time, iterations, solve_time, max_constraint_violation,
    time, q, qd, qdd, u (points x ...), outputs {name: array}, and the state error
    of re-simulating the optimal inputs (max_state_error, max_coordinate_error,
    max_rate_error, or resimulation_failure). With check (the default) a result
    that did not converge or whose re-simulation failed raises biodyn.Error, as
    `biodyn optimize` exits 1."""
    if isinstance(problem, dict):
        p = dict(problem)
        if "model" in p:
            p["model"] = _absolute(p["model"])
        if isinstance(p.get("guess"), dict) and "file" in p["guess"]:
            p["guess"] = dict(p["guess"], file=_os.path.abspath(_os.fspath(p["guess"]["file"])))
        p.pop("output", None)  # nothing is written
        with _AsFile(p, "problem") as path:
            r = Result(_optimize(path, intervals))
    elif isinstance(problem, (str, _os.PathLike)):
        r = Result(_optimize(_os.fspath(problem), intervals))
    else:
        raise Error(f"optimize: expected a problem file's path or a dict, got {type(problem).__name__}")
    if check and not r.converged:
        raise Error(f"Ipopt did not converge ({r.status} after {r.iterations} iterations)")
    if check and "resimulation_failure" in r:
        raise Error("the re-simulation of the optimal inputs failed: " + r.resimulation_failure)
    return r


def _read_table(path):
    """A study's CSV as {header: array} (an empty cell, a gap, is NaN here)."""
    with open(path, newline="") as f:
        rows = list(_csv.reader(f))
    if not rows:
        return {}
    header, body = rows[0], rows[1:]
    columns = {}
    for k, name in enumerate(header):
        cells = [row[k] if k < len(row) else "" for row in body]
        try:
            columns[name] = _np.array([float(c) if c != "" else _np.nan for c in cells])
        except ValueError:
            columns[name] = cells  # a column of text
    return columns


def study(name, out=None, preset=None, parameters=None, model=None, quiet=True, **options):
    """Runs a study (biodyn.studies() lists them and their options) and returns
    its JSON summary as a Result. With out=DIR the files are written there (as
    `biodyn study NAME --out DIR`) and listed under "files"; without, they go to a
    temporary folder and the CSV tables come back under "tables"
    ({file name: {column header: array}}). Options as keywords
    (biodyn.study("extremal_angles", step=0.5)); parameters by name (SI)."""
    def run(folder):
        summary = _run_study(name, folder, preset, parameters, model, options, quiet)
        with open(summary) as f:
            return Result(_json.load(f))

    if out is not None:
        return run(_os.fspath(out))
    with _tempfile.TemporaryDirectory(prefix="biodyn-study-") as folder:
        r = run(folder)
        r["tables"] = {_os.path.basename(p): _read_table(p) for p in r.get("files", []) if p.endswith(".csv")}
        r["files"] = [_os.path.basename(p) for p in r.get("files", [])]
        return r
