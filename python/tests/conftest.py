"""Shared fixtures of the module's tests: the CLI (BIODYN_CLI, for comparisons)
and the source tree (BIODYN_SOURCE_DIR); ctest sets both and PYTHONPATH."""
import json as _json
import os
import subprocess

import pytest

SOURCE_DIR = os.environ.get("BIODYN_SOURCE_DIR", os.path.abspath(os.path.join(os.path.dirname(__file__), "../..")))


@pytest.fixture
def source_dir():
    return SOURCE_DIR


@pytest.fixture
def cli():
    """Runs `biodyn ARGS --json` and returns the parsed JSON."""
    path = os.path.abspath(os.environ.get("BIODYN_CLI", os.path.join(SOURCE_DIR, "build/cli/biodyn")))
    if not os.access(path, os.X_OK):
        pytest.fail(f"no biodyn CLI at {path} (set BIODYN_CLI)")

    def run(*args, cwd=None, json=True):
        proc = subprocess.run([path, *args, *(["--json"] if json else [])], capture_output=True, text=True, cwd=cwd,
                              timeout=600)
        assert proc.returncode == 0, proc.stderr
        return _json.loads(proc.stdout) if json else proc.stdout

    return run
