#!/usr/bin/env bash
# Times every study of `biodyn studies` (wall seconds, best of REPEATS runs,
# default 3) on this machine and prints a table. Not a test: nothing fails on
# time. Results go to results/bench/studies/.
#
#   bench/run_studies.sh [BUILD_DIR]
set -euo pipefail
src="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$src/build}"
repeats="${REPEATS:-3}"
out="$src/results/bench/studies"
mkdir -p "$out"
biodyn="$build/cli/biodyn"
[ -x "$biodyn" ] || { echo "run_studies: error: $biodyn not built (bash scripts/build.sh)" >&2; exit 1; }
echo "machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
printf "%-26s %10s\n" study "best [s]"
for name in $("$biodyn" studies | awk '/^[a-z]/ {print $1}'); do
  best=""
  for _ in $(seq "$repeats"); do
    start=$(date +%s.%N)
    "$biodyn" study "$name" --out "$out" >/dev/null
    end=$(date +%s.%N)
    best=$(awk -v s="$start" -v e="$end" -v b="$best" 'BEGIN { t = e - s; print (b == "" || t < b) ? t : b }')
  done
  printf "%-26s %10.3f\n" "$name" "$best"
done
