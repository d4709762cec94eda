"""Each example of examples/python runs (matplotlib's Agg backend, into a
temporary folder), writes its figure and prints the figures it should."""
import os
import re
import subprocess
import sys

import pytest

EXAMPLES = os.path.join(os.environ.get("BIODYN_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "../..")),
                        "examples/python")


def run(name, tmp_path):
    path = os.path.join(EXAMPLES, name + ".py")
    assert len(open(path).read().splitlines()) <= 30, "an example stays under about 30 lines"
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, path, str(tmp_path / "out")], capture_output=True, text=True, env=env,
                          timeout=900)
    assert proc.returncode == 0, proc.stderr
    png = tmp_path / "out" / (name + ".png")
    assert png.exists() and png.stat().st_size > 10000 and png.read_bytes()[:4] == b"\x89PNG"
    return proc.stdout


def numbers(line):
    return [float(x) for x in re.findall(r"-?\d+\.\d+", line)]


def test_table_2_1(tmp_path):
    out = run("table_2_1", tmp_path).splitlines()
    # docs/results.md, Table 2.1 (biodyn's column): min, crank, max, crank in degrees.
    expected = {"theta1 (hip)": [11.41, 123.23, 61.93, 299.05], "theta2 (calf)": [104.32, 224.67, 148.90, 39.85],
                "knee": [60.44, 85.00, 129.79, 265.00]}
    for name, values in expected.items():
        line = next(l for l in out if l.startswith(name))
        assert numbers(line[len(name):]) == pytest.approx(values, abs=0.011), line


def test_fastest_revolution(tmp_path):
    out = run("fastest_revolution", tmp_path)
    t = numbers(out.splitlines()[0])[0]
    assert t == pytest.approx(0.25761559, abs=1e-6), out  # docs/results.md (a), 100 intervals
    share = float(re.search(r"(\d+)% of the points", out).group(1))
    assert share >= 80, out


def test_rowing_steady_stroke(tmp_path):
    out = run("rowing_steady_stroke", tmp_path)
    # The study's fixed point re-simulated by the module returns to itself.
    q_off, rate_off = [float(x) for x in re.findall(r"off by ([0-9.e+-]+)", out)]
    assert q_off < 1e-5 and rate_off < 1e-4, out
    knee = [float(x) for x in re.findall(r"knee (-?[\d.]+) to (-?[\d.]+) deg", out)[0]]
    assert knee[1] == pytest.approx(164.0, abs=0.5), out  # the study's target finish


def test_own_model(tmp_path):
    out = run("own_model", tmp_path)
    assert out.startswith("my_double_pendulum ['a1', 'a2']"), out
    drift = float(re.search(r"energy drift ([0-9.e+-]+) J", out).group(1))
    assert drift < 1e-5, out
