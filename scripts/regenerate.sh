#!/usr/bin/env bash
# Copies the kernels the build just generated (build/generated/) over the
# committed ones (generated/), after a change to a model file or the
# generator. Builds first.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
for dir in build/generated/*/; do
  name=$(basename "$dir")
  mkdir -p "generated/$name"
  cp "$dir/$name.hpp" "$dir/$name.cpp" "generated/$name/"
done
# Kernels of models whose file is gone.
for dir in generated/*/; do
  name=$(basename "$dir")
  [ -f "models/$name.yaml" ] || { echo "removing generated/$name (no models/$name.yaml)"; rm -rf "generated/$name"; }
done
git status --short generated/
