#!/usr/bin/env bash
# Installs the Debian packages biodyn needs, only those missing. Run as root
# (or with sudo available) on Debian 12. Safe to run again.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  ccache                              # shared compiler cache: cheap rebuilds
  libeigen3-dev                       # dense linear algebra (runtime)
  libboost-dev                        # Boost.Math root bracketing (TOMS 748) in the studies
  libginac-dev libcln-dev             # symbolic derivation (generator)
  libyaml-cpp-dev                     # model files (generator)
  nlohmann-json3-dev                  # JSON output (CLI)
  coinor-libipopt-dev                 # optimal control
  libsuitesparse-dev                  # sparse factorisations
  libsundials-dev                     # integration with events
  libnlopt-dev libnlopt-cxx-dev       # derivative-free searches
  libgtest-dev libgmock-dev           # tests
  libbenchmark-dev                    # benchmarks
  clang-14 libclang-rt-14-dev         # scripts/fuzz.sh: libFuzzer targets under the sanitizers
  time                                # scripts/test.sh: CPU time of each step
  libsimbody-dev                      # bench/compare.sh only: the right-hand side against Simbody
  libmujoco-dev                       # bench/compare.sh only: ... and against MuJoCo
  gnuplot-nox                         # plots
  python3 python3-numpy python3-scipy python3-sympy  # independent reference checks
  python3-dev pybind11-dev python3-pytest     # the Python module (python/) and its tests
  python3-matplotlib python3-setuptools python3-pip  # its examples; pip install --no-build-isolation .
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install_deps: error: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
  sudo=sudo
fi
echo "install_deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install_deps: done"
