#!/usr/bin/env bash
# The same model file gives the same bytes, run after run.
set -euo pipefail
gen=$1 models=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failed=0 passed=0
for f in "$models"/*.yaml; do
  name=$(basename "$f" .yaml)
  "$gen" "$f" --out "$tmp/a/$name" --quiet
  "$gen" "$f" --out "$tmp/b/$name" --quiet
  if diff -r "$tmp/a/$name" "$tmp/b/$name" >/dev/null; then passed=$((passed + 1)); else
    echo "not deterministic: $f"; failed=$((failed + 1)); fi
done
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
