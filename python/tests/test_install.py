"""The module installed two ways, then imported from the install alone:
`cmake --install` into a temporary prefix, and `pip install --no-build-isolation`
from the source tree (offline, a build of its own: minutes)."""
import os
import subprocess
import sys
import time

SOURCE = os.environ["BIODYN_SOURCE_DIR"]
BUILD = os.environ["BIODYN_BUILD_DIR"]
USE = ("import biodyn, numpy; m = biodyn.Model('bicycle_1dof'); r = m.eval(q=[1.0], qd=[2.0]);"
       "s = m.simulate(t_end=0.1, qd0=[2.0]); print(biodyn.__file__, r.qdd.shape, len(s.time))")


def use(site):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = site
    proc = subprocess.run([sys.executable, "-c", USE], capture_output=True, text=True, env=env, cwd="/")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith(site), proc.stdout  # this install, not the build tree
    assert "(5,) 11" in proc.stdout, proc.stdout


def test_cmake_install(tmp_path):
    prefix = tmp_path / "prefix"
    subprocess.run([os.environ.get("CMAKE_COMMAND", "cmake"), "--install", BUILD, "--prefix", str(prefix)],
                   check=True, capture_output=True)
    site = subprocess.run([sys.executable, "-c", "import sysconfig; print(sysconfig.get_path('platlib', 'posix_prefix',"
                           f" vars={{'platbase': '{prefix}', 'base': '{prefix}'}}))"],
                          capture_output=True, text=True, check=True).stdout.strip()
    use(site)


def test_pip_install(tmp_path):
    target = tmp_path / "site"
    start = time.time()
    # The build tree's generator (CMake's BIODYN_GENERATOR), not a second build of it.
    # setup.py's own build folder (build-pip/ of the source tree, beside build/,
    # so ccache shares its objects).
    env = dict(os.environ, PIP_NO_INDEX="1", BIODYN_CMAKE_ARGS=f"-DBIODYN_GENERATOR={BUILD}/generator/biodyn-gen")
    proc = subprocess.run([sys.executable, "-m", "pip", "install", "--no-build-isolation", "--no-deps", "--no-index",
                           "--target", str(target), SOURCE], capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    print(f"pip install: {time.time() - start:.0f} s")
    use(str(target))
