#!/usr/bin/env bash
# Builds and runs the biodyn benchmarks and prints a compact table.
#
#   bench/run_benchmarks.sh [BUILD_DIR]      (default: build/ in the source tree)
#
# Writes to results/bench/ (in the source tree):
#   derive.json            derive_bench (generator: parse + derive + kernels + emit)
#   kernels.json           kernel_bench (runtime kernels, medians of 5 repetitions)
#   compile.json           g++ -O2 -c time of the emitted pendulum_chain_N.cpp
#   derive.txt, kernels.txt, compile.log   console output
#   summary.txt            the table printed at the end
#
# Environment:
#   BIODYN_BENCH_COMPILE_N   chain sizes whose emitted .cpp is compiled
#                            (default "20 40 60"; "" skips; N = 60 alone takes
#                            minutes and over 2 GB of memory)
#   BIODYN_BENCH_DERIVE_ARGS extra arguments for derive_bench (such as
#                            --max_n=20 or --lagrange_max_n=60)
#   CXX                      compiler for the compile-time step (default g++)
#
# Benchmarks measure; nothing here fails on timing.
set -euo pipefail

src="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$src/bench/configure.sh"
build="${1:-$src/build}"
out="$src/results/bench"
py=/usr/bin/python3
compile_ns="${BIODYN_BENCH_COMPILE_N-20 40 60}"
cxx="${CXX:-g++}"

mkdir -p "$out"

echo "== configure and build ($build)"
configure_build "$build"
targets=(kernel_bench)
have_gen=0
if ninja -C "$build" -t targets all 2>/dev/null | grep -q '^derive_bench:'; then
  targets+=(derive_bench biodyn-gen)
  have_gen=1
fi
ninja -C "$build" "${targets[@]}"

echo "== machine: $(nproc) cores, $(uname -m), load average $(cut -d' ' -f1-3 /proc/loadavg)"

if [[ $have_gen == 1 ]]; then
  echo "== derive_bench (about 30-40 s)"
  # shellcheck disable=SC2086
  "$build/bench/derive_bench" ${BIODYN_BENCH_DERIVE_ARGS:-} \
    --benchmark_out="$out/derive.json" --benchmark_out_format=json | tee "$out/derive.txt"
else
  echo "== derive_bench not built (no generator); skipped"
  rm -f "$out/derive.json"
fi

echo "== kernel_bench (about 20 s)"
"$build/bench/kernel_bench" --benchmark_repetitions=5 --benchmark_min_time=0.1 \
  --benchmark_report_aggregates_only=true \
  --benchmark_out="$out/kernels.json" --benchmark_out_format=json | tee "$out/kernels.txt"

# Compile time of the emitted code: generate pendulum_chain_N (Jacobian
# derivation, as the build does) into a temporary folder and compile it the
# way the build would (-O2, C++20, runtime headers).
rm -f "$out/compile.json"
if [[ $have_gen == 1 && -n "$compile_ns" ]]; then
  tmp="$(mktemp -d)"
  trap 'rm -rf "$tmp"' EXIT
  : >"$out/compile.log"
  records=()
  for n in $compile_ns; do
    echo "== compile pendulum_chain_$n.cpp with $cxx -O2"
    "$build/generator/biodyn-gen" chain "$n" --out "$tmp/pendulum_chain_$n.yaml"
    "$build/generator/biodyn-gen" "$tmp/pendulum_chain_$n.yaml" --out "$tmp/gen$n" --quiet
    cpp="$tmp/gen$n/pendulum_chain_$n.cpp"
    bytes=$(stat -c %s "$cpp")
    /usr/bin/time -f "%e %U %M" -o "$tmp/time$n" \
      "$cxx" -std=c++20 -O2 -c -I"$src/runtime/include" -I"$tmp/gen$n" "$cpp" -o "$tmp/gen$n/out.o" \
      >>"$out/compile.log" 2>&1
    read -r wall user rss_kb <"$tmp/time$n"
    echo "   $wall s wall, $user s user, peak $((rss_kb / 1024)) MB, source $bytes bytes" | tee -a "$out/compile.log"
    records+=("{\"N\": $n, \"wall_s\": $wall, \"user_s\": $user, \"peak_rss_kb\": $rss_kb, \"source_bytes\": $bytes, \"compiler\": \"$cxx -O2\"}")
  done
  (IFS=,; echo "[${records[*]}]") >"$out/compile.json"
fi

echo
"$py" - "$out" <<'EOF' | tee "$out/summary.txt"
import json, os, sys

out = sys.argv[1]

def load(name):
    path = os.path.join(out, name)
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)

def fmt_s(x):
    return "-" if x is None else (f"{x:.4f}" if x < 1 else f"{x:.2f}")

scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}

derive = load("derive.json")
compile_ = load("compile.json") or []
compile_by_n = {c["N"]: c for c in compile_}
if derive:
    ctx = derive["context"]
    print(f"machine: {ctx.get('num_cpus')} x {ctx.get('mhz_per_cpu')} MHz, load average "
          f"{', '.join(f'{x:.2f}' for x in ctx.get('load_avg', []))} at derive_bench start")
    rows = {}
    for b in derive["benchmarks"]:
        if b.get("run_type") != "iteration":
            continue
        kind = b["name"].split("/")[1]
        n = int(b["N"])
        u = scale[b["time_unit"]]
        rows.setdefault(n, {})[kind] = dict(cpu=b["cpu_time"] * u, wall=b["real_time"] * u, **b)
    print()
    print("Generator: parse + derive + build_kernels + emit_model, pendulum_chain_N (CPU seconds per run)")
    print(f"{'N':>3} {'jacobian_s':>10} {'lagrange_s':>10} {'ops_before':>11} {'ops_CSE':>9} "
          f"{'lag_ops_CSE':>11} {'src_bytes':>10} | jacobian split: {'parse':>6} {'derive':>6} {'kernels':>7} {'emit':>6}"
          f" | {'g++ -O2 s':>9} {'peak MB':>7}")
    for n in sorted(rows):
        j, l = rows[n].get("jacobian"), rows[n].get("lagrange")
        c = compile_by_n.get(n)
        split = (f"{j['parse_s']:6.3f} {j['derive_s']:6.3f} {j['kernels_s']:7.3f} {j['emit_s']:6.3f}"
                 if j else f"{'-':>6} {'-':>6} {'-':>7} {'-':>6}")
        num = lambda b, key: "-" if b is None else f"{b[key]:.0f}"
        c_s = "-" if c is None else f"{c['wall_s']:.1f}"
        c_mb = "-" if c is None else str(c["peak_rss_kb"] // 1024)
        print(f"{n:>3} {fmt_s(j and j['cpu']):>10} {fmt_s(l and l['cpu']):>10} "
              f"{num(j, 'ops_before_cse'):>11} {num(j, 'ops_after_cse'):>9} "
              f"{num(l, 'ops_after_cse'):>11} {num(j, 'source_bytes'):>10} "
              f"| {'':16}{split} | {c_s:>9} {c_mb:>7}")
    print("(ops: sum over kernels, Jacobian derivation unless marked lag; split: CPU s per stage; "
          "g++: wall s to compile the emitted Jacobian .cpp)")

kernels = load("kernels.json")
if kernels:
    med = {}
    for b in kernels["benchmarks"]:
        if b.get("aggregate_name") != "median":
            continue
        name = b["run_name"]
        ns = b["cpu_time"] * scale[b["time_unit"]] * 1e9
        med[name] = dict(ns=ns, **b)
    models = []
    for name in med:
        kind, model = name.split("/")[0], name.split("/")[1]
        if model not in models:
            models.append(model)
    print()
    print("Runtime kernels (ns per call, CPU time, median of 5)")
    print(f"{'model':<18} {'nq':>3} {'ni':>3} {'nd':>3} {'forward_dyn':>11} {'mass_matrix':>11} "
          f"{'reduced_M':>9} {'solve_pos 1e-3':>14} {'it':>3} {'solve_pos 1e-2':>14} {'it':>3}")
    for m in models:
        f = med.get(f"forward_dynamics/{m}")
        mm = med.get(f"mass_matrix/{m}")
        rm = med.get(f"reduced_mass_matrix/{m}")
        s3 = med.get(f"solve_positions/{m}/step:0.001")
        s2 = med.get(f"solve_positions/{m}/step:0.01")
        g = lambda b: "-" if b is None else f"{b['ns']:.1f}"
        it = lambda b: "-" if b is None else f"{b['newton_iterations']:.0f}"
        print(f"{m:<18} {f['nq']:>3.0f} {f['ni']:>3.0f} {f['nd']:>3.0f} {g(f):>11} {g(mm):>11} {g(rm):>9} "
              f"{g(s3):>14} {it(s3):>3} {g(s2):>14} {it(s2):>3}")
    print("(solve_pos: Newton from the previous solution after the independent coordinates moved by 1e-3 / 1e-2; "
          "it: Newton iterations; only models with constraints)")
print()
print(f"JSON: {out}/derive.json, {out}/kernels.json, {out}/compile.json")
EOF
