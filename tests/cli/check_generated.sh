#!/usr/bin/env bash
# The committed kernels (generated/NAME) must be byte for byte what the
# generator emits now (BUILD/generated/NAME).
set -uo pipefail
fresh=$1 committed=$2
name=$(basename "$committed")
if [ ! -d "$committed" ]; then
  echo "no committed kernels for $name in generated/: run scripts/regenerate.sh and commit generated/$name"
  exit 1
fi
if ! diff -r "$fresh" "$committed" >/dev/null; then
  echo "generated/$name is stale: the generator now emits something else; run scripts/regenerate.sh and commit"
  diff -r "$fresh" "$committed" | head -20
  exit 1
fi
echo "generated/$name is up to date"
