#!/usr/bin/env bash
# Side-by-side benchmarks on the planar chain pendulum_chain_N, one run, one
# table of ratios (docs/performance.md, "biodyn against SymPy, Simbody and
# MuJoCo"):
#
#   (i)   derive + emit: biodyn-gen (derive_bench: parse, derive, kernels,
#         emit; and the biodyn-gen process end to end), N = 5 ... 60, against
#         SymPy's KanesMethod and LagrangesMethod (bench/sympy_chain.py:
#         equations of motion, then CSE and C printing), N = 5, 10, 20, 40
#   (ii)  compile: g++ -O2 -c of each chain's emitted .cpp, CPU s and peak MB
#   (iii) right-hand side qdd(q, qd, u): biodyn::forward_dynamics against
#         Simbody and MuJoCo (bench/simbody_bench.cpp, the same chain with pin
#         or hinge joints, checked to agree to 1e-10 first), N = 5 ... 60
#
#   bench/compare.sh [BUILD_DIR]        (default: build-bench/ in the source tree)
#
# BUILD_DIR is the benchmark's own build: configured with
# -DBIODYN_BENCH_CHAINS="5;10;20;40;60" (the big chain models are generated
# and compiled only there) and without tests.
#
# Environment:
#   BIODYN_BENCH_SYMPY_CAP   CPU-time cap per SymPy run in s (default 300);
#                            a capped run is reported as "> cap"
#   BIODYN_BENCH_DERIVE_N    chain sizes of (i) and (ii) for biodyn (default "5 10 20 40 60")
#   BIODYN_BENCH_SYMPY_N     chain sizes of (i) for SymPy (default "5 10 20 40"; "" for none)
#   BIODYN_BENCH_RHS_N       chain sizes of (iii) (default "5 10 20 40 60")
#
# Writes results/bench/compare/: derive.json, simbody.json (all three
# engines), sympy.jsonl, gen_process.json, compile.json, table.txt, and the
# tables of docs/performance.md in results/bench/tables/compare_{sympy,simbody}.md
# (bench/update_docs.py). Benchmarks measure; only a failed cross-check
# (SymPy, Simbody or MuJoCo against biodyn) makes this exit non-zero.
set -euo pipefail

src="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$src/build-bench}"
out="$src/results/bench/compare"
py=/usr/bin/python3
derive_ns="${BIODYN_BENCH_DERIVE_N:-5 10 20 40 60}"
sympy_ns="${BIODYN_BENCH_SYMPY_N-5 10 20 40}"
rhs_ns="${BIODYN_BENCH_RHS_N:-5 10 20 40 60}"
cap="${BIODYN_BENCH_SYMPY_CAP:-300}"
mkdir -p "$out"

# Every chain size needed by (ii), plus 10 for the SymPy cross-check.
chains="$(echo "$rhs_ns 10" | tr ' ' '\n' | sort -n -u | paste -sd ';')"
echo "== configure and build $build (chains $chains)"
launcher=()
if command -v ccache >/dev/null; then  # as scripts/build.sh: shared with the other builds
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$(cd "$src/.." && pwd)}" CCACHE_NOHASHDIR=true
fi
cmake -S "$src" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DBIODYN_BUILD_TESTS=OFF "${launcher[@]}" \
  "-DBIODYN_BENCH_CHAINS=$chains" >/dev/null
start=$(date +%s)
cmake --build "$build" --target biodyn-gen derive_bench simbody_bench biodyn
echo "   build: $(($(date +%s) - start)) s wall"
echo "== machine: $(nproc) cores, $(uname -m), load average $(cut -d' ' -f1-3 /proc/loadavg)"
export BIODYN_BENCH_LOAD_START=$(cut -d' ' -f1 /proc/loadavg)

max_derive=$(echo "$derive_ns" | tr ' ' '\n' | sort -n | tail -1)
echo "== (i) derive_bench, Jacobian derivation, N <= $max_derive"
"$build/bench/derive_bench" --max_n="$max_derive" --lagrange_max_n=0 --benchmark_filter='jacobian' \
  --benchmark_out="$out/derive.json" --benchmark_out_format=json

echo "== (i) biodyn-gen processes (chain N, then the model file to C++), wall s"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
records=()
for n in $derive_ns; do
  s=$(date +%s.%N)
  "$build/generator/biodyn-gen" chain "$n" --out "$tmp/pendulum_chain_$n.yaml"
  "$build/generator/biodyn-gen" "$tmp/pendulum_chain_$n.yaml" --out "$tmp/gen$n" --quiet
  e=$(date +%s.%N)
  wall=$("$py" -c "print(f'{$e - $s:.4f}')")
  echo "   N = $n: $wall s"
  records+=("{\"N\": $n, \"wall_s\": $wall}")
done
(IFS=,; echo "[${records[*]}]") >"$out/gen_process.json"

echo "== (ii) g++ -O2 -c of the emitted kernels (CPU s, peak MB)"
records=()
for n in $derive_ns; do
  /usr/bin/time -f "%U %M" -o "$tmp/time" g++ -std=c++20 -O2 -c -I"$src/runtime/include" -I"$tmp/gen$n" \
    "$tmp/gen$n/pendulum_chain_$n.cpp" -o "$tmp/gen$n/pendulum_chain_$n.o"
  read -r cpu kb <"$tmp/time"
  echo "   N = $n: $cpu s, $((kb / 1024)) MB, $(stat -c %s "$tmp/gen$n/pendulum_chain_$n.cpp") bytes"
  records+=("{\"N\": $n, \"cpu_s\": $cpu, \"peak_mb\": $((kb / 1024)), \"bytes\": $(stat -c %s "$tmp/gen$n/pendulum_chain_$n.cpp")}")
done
(IFS=,; echo "[${records[*]}]") >"$out/compile.json"

echo "== (iii) simbody_bench: biodyn, Simbody, MuJoCo (checks the accelerations first)"
filter="rhs/.*/($(echo "$rhs_ns" | tr ' ' '|'))\$"
"$build/bench/simbody_bench" --benchmark_filter="$filter" --benchmark_repetitions=5 --benchmark_min_time=0.2 \
  --benchmark_report_aggregates_only=true --benchmark_out="$out/simbody.json" --benchmark_out_format=json

echo "== (i) SymPy (cap $cap s CPU per run) and the table"
"$py" "$src/bench/compare.py" --out "$out" --biodyn "$build/cli/biodyn" --cap "$cap" --derive-n $derive_ns \
  --sympy-n $sympy_ns |
  tee "$out/table.txt"
