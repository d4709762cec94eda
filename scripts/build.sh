#!/usr/bin/env bash
# Configures and builds biodyn into BUILD_DIR (default: build), Release.
# Extra arguments go to cmake, e.g. -DBIODYN_SANITIZE=ON.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${BUILD_DIR:-build}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
ninja -C "$build_dir"
