"""Builds the Python module biodyn with the project's CMake for
`pip install --no-build-isolation .` (offline, Debian's setuptools): configures
the source tree into build-pip/ (Release, only what the module needs), builds
the target biodyn_python and puts the extension beside the package
python/biodyn. Model.from_file in the installed module uses the generator
built in build-pip/ (keep the tree, or set $BIODYN_GEN). $BIODYN_CMAKE_ARGS adds
arguments to CMake's, such as -DBIODYN_GENERATOR=/path/to/biodyn-gen to use an
existing generator."""
import os
import re
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))
VERSION = re.search(r"project\(biodyn VERSION ([0-9.]+)", open(os.path.join(ROOT, "CMakeLists.txt")).read()).group(1)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = os.environ.get("BIODYN_PIP_BUILD_DIR", os.path.join(ROOT, "build-pip"))
        args = ["cmake", "-S", ROOT, "-B", build, "-DCMAKE_BUILD_TYPE=Release", f"-DPython3_EXECUTABLE={sys.executable}",
                "-DBIODYN_BUILD_TESTS=OFF", "-DBIODYN_BUILD_BENCHMARKS=OFF", "-DBIODYN_INSTALL=OFF"]
        args += os.environ.get("BIODYN_CMAKE_ARGS", "").split()  # e.g. -DBIODYN_GENERATOR=/path/to/biodyn-gen
        if shutil.which("ninja"):
            args += ["-G", "Ninja"]
        if shutil.which("ccache"):
            args.append("-DCMAKE_CXX_COMPILER_LAUNCHER=ccache")
        # As scripts/build.sh: relative paths let ccache share objects with build/.
        env = dict(os.environ)
        env.setdefault("CCACHE_BASEDIR", os.path.dirname(ROOT))
        env.setdefault("CCACHE_NOHASHDIR", "true")
        subprocess.run(args, check=True, env=env)
        subprocess.run(["cmake", "--build", build, "--target", "biodyn_python"], check=True, env=env)
        built = os.path.join(build, "python", "biodyn")
        target = os.path.dirname(os.path.abspath(self.get_ext_fullpath(ext.name)))
        os.makedirs(target, exist_ok=True)
        shutil.copy2(os.path.join(built, os.path.basename(self.get_ext_filename(ext.name))), target)


setup(
    name="biodyn",
    version=VERSION,
    description="Equations of motion of human-movement models from YAML: evaluation, simulation, optimal control",
    packages=["biodyn"],
    package_dir={"": "python"},
    ext_modules=[Extension("biodyn._biodyn", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    python_requires=">=3.9",
    install_requires=["numpy"],
    zip_safe=False,
    options={"build": {"build_base": "build-pip/setuptools"}},  # not the CMake build/ of scripts/build.sh
)
