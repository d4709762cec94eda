#!/usr/bin/env bash
# The quick start's first command: installs what is missing, builds, and runs
# the main demo (the rower's legs over the drive), writing results/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
mkdir -p results
./build/examples/rowing_sweep results
./build/cli/biodyn eval rowing_legs --q q1=1.0 --qd q1=-0.5 --u T_knee=100
# The same from Python (the module of the build tree): Table 2.1 of seed 001.
PYTHONPATH=build/python MPLBACKEND=Agg /usr/bin/python3 examples/python/table_2_1.py results
echo "demo: results in $(pwd)/results"
