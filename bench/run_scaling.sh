#!/usr/bin/env bash
# Issue 6: generator scaling and the dense-sparse crossover.
#
#   bench/run_scaling.sh [BUILD_DIR]     (default: build/ in the source tree)
#
# 1. For pendulum_chain_N, loop_ladder_N (link angles) and
#    loop_ladder_bodies_N: CPU seconds of biodyn-gen (parse, derive, reduce,
#    CSE, emit), operations after CSE (sum over kernels), and the CPU seconds
#    and peak memory of `g++ -O2 -c` on the emitted .cpp, with kernel
#    splitting (default) and without (--no-split); fitted growth exponents.
# 2. scale_bench (kernel_bench over large generated models, built with
#    -DBIODYN_BENCH_SCALE_MODELS=ON): forward dynamics and the position solve
#    with dense (Eigen) and sparse (SuiteSparse) factorisations, and the
#    crossover sizes recorded in runtime/include/biodyn/sparse.hpp.
#
# Environment:
#   BIODYN_SCALING_N          sizes for derive + emit (default "5 10 20 40 60")
#   BIODYN_SCALING_COMPILE_N  sizes compiled, split kernels (default "10 20 40 60")
#   BIODYN_SCALING_NOSPLIT_N  sizes compiled without splitting (default "10 20 40")
#   BIODYN_SCALING_FAMILIES   default "chain ladder bodies"
#   BIODYN_SCALING_SKIP_CROSSOVER=1  skips step 2
#   CXX                       compiler (default g++)
#
# Writes results/bench/scaling.json, crossover.json and summary_scaling.txt.
# Benchmarks measure; nothing here fails on timing.
set -euo pipefail

src="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$src/bench/configure.sh"
build="${1:-$src/build}"
out="$src/results/bench"
py=/usr/bin/python3
cxx="${CXX:-g++}"
sizes="${BIODYN_SCALING_N-5 10 20 40 60}"
compile_sizes=" ${BIODYN_SCALING_COMPILE_N-10 20 40 60} "
nosplit_sizes=" ${BIODYN_SCALING_NOSPLIT_N-10 20 40} "
families="${BIODYN_SCALING_FAMILIES-chain ladder bodies}"
mkdir -p "$out"

echo "== configure and build biodyn-gen ($build)"
configure_build "$build"
ninja -C "$build" biodyn-gen
gen="$build/generator/biodyn-gen"
echo "== machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
records=()
compile() {  # compile FOLDER NAME -> "user_s peak_kb"
  /usr/bin/time -f "%U %M" -o "$tmp/time" \
    "$cxx" -std=c++20 -O2 -c -I"$src/runtime/include" -I"$1" "$1/$2.cpp" -o "$1/$2.o"
  cat "$tmp/time"
}
for family in $families; do
  for n in $sizes; do
    case $family in
      chain) name=pendulum_chain_$n; "$gen" chain "$n" --out "$tmp/$name.yaml" ;;
      ladder) name=loop_ladder_$n; "$gen" ladder "$n" --out "$tmp/$name.yaml" ;;
      bodies) name=loop_ladder_bodies_$n; "$gen" ladder "$n" --bodies --out "$tmp/$name.yaml" ;;
    esac
    /usr/bin/time -f "%U" -o "$tmp/gen_time" "$gen" "$tmp/$name.yaml" --out "$tmp/split" >"$tmp/gen.txt"
    gen_s=$(cat "$tmp/gen_time")
    ops=$(awk 'NR > 2 {s += $3} END {print s}' "$tmp/gen.txt")
    bytes=$(stat -c %s "$tmp/split/$name.cpp")
    record="\"family\": \"$family\", \"N\": $n, \"gen_cpu_s\": $gen_s, \"ops_after_cse\": $ops, \"source_bytes\": $bytes"
    line="$family N=$n: biodyn-gen $gen_s s, $ops ops after CSE, $bytes bytes"
    if [[ "$compile_sizes" == *" $n "* ]]; then
      read -r cs ckb < <(compile "$tmp/split" "$name")
      record+=", \"compile_split_s\": $cs, \"compile_split_kb\": $ckb"
      line+="; g++ -O2 split $cs s, $((ckb / 1024)) MB"
    fi
    if [[ "$nosplit_sizes" == *" $n "* ]]; then
      "$gen" "$tmp/$name.yaml" --out "$tmp/whole" --no-split --quiet
      read -r cs ckb < <(compile "$tmp/whole" "$name")
      record+=", \"compile_whole_s\": $cs, \"compile_whole_kb\": $ckb"
      line+="; unsplit $cs s, $((ckb / 1024)) MB"
    fi
    echo "$line"
    records+=("{$record}")
    rm -rf "$tmp/split" "$tmp/whole"
  done
done
(IFS=,; echo "[${records[*]}]") >"$out/scaling.json"

if [[ "${BIODYN_SCALING_SKIP_CROSSOVER:-0}" != 1 ]]; then
  echo "== scale_bench (builds the large models: several minutes)"
  cmake -S "$src" -B "$build" -DBIODYN_BENCH_SCALE_MODELS=ON >/dev/null
  ninja -C "$build" scale_bench
  "$build/bench/scale_bench" --benchmark_filter='_(dense|sparse)/' --benchmark_repetitions=5 \
    --benchmark_min_time=0.05 --benchmark_report_aggregates_only=true \
    --benchmark_out="$out/crossover.json" --benchmark_out_format=json >"$out/crossover.txt"
fi

"$py" - "$out" <<'PY' | tee "$out/summary_scaling.txt"
import json, math, os, sys
out = sys.argv[1]
rows = json.load(open(os.path.join(out, "scaling.json")))

def fit(points):
    """Least-squares slope of log y against log N, for N >= 10."""
    pts = [(math.log(n), math.log(y)) for n, y in points if n >= 10 and y > 0]
    if len(pts) < 2:
        return None
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    return sum((x - mx) * (y - my) for x, y in pts) / sum((x - mx) ** 2 for x, _ in pts)

print("Generator scaling (CPU s; g++ -O2 -c of the emitted .cpp, CPU s and peak MB)")
print(f"{'model':<22} {'biodyn-gen s':>12} {'ops (CSE)':>10} {'bytes':>10} {'g++ split s':>11} {'MB':>5} {'g++ whole s':>11} {'MB':>5}")
names = {"chain": "pendulum_chain_", "ladder": "loop_ladder_", "bodies": "loop_ladder_bodies_"}
fmt = lambda r, k, f: f.format(r[k]) if k in r else "-"
for r in rows:
    print(f"{names[r['family']] + str(r['N']):<22} {r['gen_cpu_s']:>12.2f} {r['ops_after_cse']:>10.0f} {r['source_bytes']:>10} "
          f"{fmt(r, 'compile_split_s', '{:.1f}'):>11} {(str(r['compile_split_kb'] // 1024) if 'compile_split_kb' in r else '-'):>5} "
          f"{fmt(r, 'compile_whole_s', '{:.1f}'):>11} {(str(r['compile_whole_kb'] // 1024) if 'compile_whole_kb' in r else '-'):>5}")
print()
print("Fitted exponents p in y ~ N^p (N >= 10)")
for family in names:
    fam = [r for r in rows if r["family"] == family]
    if not fam:
        continue
    parts = []
    for key, label in [("gen_cpu_s", "biodyn-gen"), ("ops_after_cse", "ops"), ("compile_split_s", "g++ split"),
                       ("compile_whole_s", "g++ whole")]:
        p = fit([(r["N"], r[key]) for r in fam if key in r])
        if p is not None:
            parts.append(f"{label} {p:.2f}")
    print(f"  {names[family]}N: " + ", ".join(parts))

path = os.path.join(out, "crossover.json")
if os.path.exists(path):
    bench = json.load(open(path))
    med = {}
    for b in bench["benchmarks"]:
        if b.get("aggregate_name") != "median":
            continue
        kind, model = b["run_name"].split("/")[:2]
        med[(kind, model)] = b
    print()
    print("Dense (Eigen) vs sparse (SuiteSparse), us per call, median of 5")
    print(f"{'model':<22} {'nq':>4} {'ni':>4} {'nd':>4} {'fd dense':>9} {'fd sparse':>9} {'ratio':>6} {'pos dense':>9} {'pos sparse':>10} {'ratio':>6}")
    models = sorted({m for _, m in med}, key=lambda m: (m.rstrip("0123456789"), int(m.rsplit("_", 1)[1])))
    crossover = {}
    for m in models:
        fd, fs = med.get(("forward_dynamics_dense", m)), med.get(("forward_dynamics_sparse", m))
        pd, ps = med.get(("solve_positions_dense", m)), med.get(("solve_positions_sparse", m))
        us = lambda b: b["cpu_time"] * {"ns": 1e-3, "us": 1.0, "ms": 1e3}[b["time_unit"]]
        g = lambda b: "-" if b is None else f"{us(b):.2f}"
        ratio = lambda d, s: "-" if d is None or s is None else f"{us(d) / us(s):.2f}"
        nq, ni, nd = (int(fd[k]) for k in ("nq", "ni", "nd"))
        print(f"{m:<22} {nq:>4} {ni:>4} {nd:>4} {g(fd):>9} {g(fs):>9} {ratio(fd, fs):>6} {g(pd):>9} {g(ps):>10} {ratio(pd, ps):>6}")
        family = m.rstrip("0123456789")
        # The size each crossover constant compares with.
        size = {"forward": nq + nd if nd else ni, "newton": nd}
        crossover.setdefault(family, []).append((size, us(fd) / us(fs), (us(pd) / us(ps)) if pd and ps else None))
    print("(ratio = dense / sparse: above 1 the sparse path is faster)")
    print()
    print("Crossovers: smallest size from which sparse was faster at every larger size measured")
    for family, pts in crossover.items():
        for key, idx, label in [("forward", 1, "forward dynamics"), ("newton", 2, "position solve (nd)")]:
            pts_k = [(p[0][key], p[idx]) for p in pts if p[idx] is not None]
            if not pts_k:
                continue
            pts_k.sort()
            cross = None
            for i in range(len(pts_k)):
                if all(r > 1 for _, r in pts_k[i:]):
                    cross = pts_k[i][0]
                    break
            print(f"  {family}N {label}: {'never (dense faster up to ' + str(pts_k[-1][0]) + ')' if cross is None else 'from ' + str(cross)}")
PY
