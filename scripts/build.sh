#!/usr/bin/env bash
# Configures and builds biodyn into BUILD_DIR (default: build), Release.
# Extra arguments go to cmake, e.g. -DBIODYN_SANITIZE=ON.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${BUILD_DIR:-build}
launcher=()
# ccache (installed by install_deps.sh) makes rebuilds and other checkouts of
# the same sources cheap; relative paths let checkouts share its cache.
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$(cd .. && pwd)}" CCACHE_NOHASHDIR=true
fi
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" "$@" >/dev/null
ninja -C "$build_dir"
