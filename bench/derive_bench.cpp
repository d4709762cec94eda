// Generator benchmark: the whole model-file -> C++ path for pendulum_chain_N,
//   parse_model_text -> derive -> build_kernels -> emit_model,
// with the Jacobian derivation (N = 5 ... 60) and the literal Lagrange
// derivation (N = 5 ... 40; it grows much faster, about 14 s at N = 40 and
// roughly a minute at N = 60 on a 2-core machine, so N = 60 is left out
// unless --lagrange_max_n=60 is given).
//
// Counters per benchmark:
//   ops_before_cse, ops_after_cse  sum over EmittedModel::kernels
//   source_bytes, header_bytes     size of the emitted .cpp and .hpp
//   parse_s, derive_s, kernels_s, emit_s
//                                  CPU time of each stage, per iteration
//
// Extra flags (besides the --benchmark_* ones):
//   --max_n=N            largest chain for both derivations (default 60)
//   --lagrange_max_n=N   largest chain for the Lagrange derivation (default 40)
#include <benchmark/benchmark.h>

#include <ctime>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "chain.hpp"
#include "derive.hpp"
#include "eliminate.hpp"
#include "emit.hpp"
#include "parse.hpp"

namespace {

using namespace biodyn::gen;
// Stage times are CPU time of this thread, like the benchmark's CPU column,
// so that they add up to it even when other work shares the machine.
double thread_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double seconds_since(double& t) {
  const double now = thread_seconds();
  const double s = now - t;
  t = now;
  return s;
}

void derive_and_emit(benchmark::State& state, Derivation derivation) {
  const int n = static_cast<int>(state.range(0));
  const std::string text = pendulum_chain_yaml(n);
  const std::string path = "pendulum_chain_" + std::to_string(n) + ".yaml";
  const char* name = derivation == Derivation::kLagrange ? "lagrange" : "jacobian";
  double parse_s = 0, derive_s = 0, kernels_s = 0, emit_s = 0;
  double ops_before = 0, ops_after = 0, source_bytes = 0, header_bytes = 0;
  for (auto _ : state) {
    double t = thread_seconds();
    const Model model = parse_model_text(text, path);
    parse_s += seconds_since(t);
    const Dynamics dynamics = derive(model, derivation);
    derive_s += seconds_since(t);
    const auto kernels = build_kernels(model, dynamics);
    kernels_s += seconds_since(t);
    const EmittedModel emitted = emit_model(model, kernels, name, sparsity_of(model, dynamics));
    emit_s += seconds_since(t);
    benchmark::DoNotOptimize(emitted.source.data());
    ops_before = ops_after = 0;
    for (const auto& k : emitted.kernels) {
      ops_before += k.ops_before_cse;
      ops_after += k.ops_after_cse;
    }
    source_bytes = static_cast<double>(emitted.source.size());
    header_bytes = static_cast<double>(emitted.header.size());
    // Destroying the model, dynamics and kernels (GiNaC trees) is part of
    // the cost of a generator run, so it stays inside the timed loop.
  }
  state.counters["N"] = n;
  state.counters["ops_before_cse"] = ops_before;
  state.counters["ops_after_cse"] = ops_after;
  state.counters["source_bytes"] = source_bytes;
  state.counters["header_bytes"] = header_bytes;
  using benchmark::Counter;
  state.counters["parse_s"] = Counter(parse_s, Counter::kAvgIterations);
  state.counters["derive_s"] = Counter(derive_s, Counter::kAvgIterations);
  state.counters["kernels_s"] = Counter(kernels_s, Counter::kAvgIterations);
  state.counters["emit_s"] = Counter(emit_s, Counter::kAvgIterations);
}

struct Case {
  int n;
  int jacobian_iterations;
  int lagrange_iterations;
};

// Iterations chosen so that the whole run stays well under two minutes on a
// 2-core machine (measured: Jacobian 0.13 s at N = 20, 4 s at N = 60;
// Lagrange 1 s at N = 20, 14 s at N = 40).
constexpr Case kCases[] = {
    {5, 50, 20}, {10, 20, 10}, {20, 5, 3}, {40, 2, 1}, {60, 1, 1},
};

int int_flag(int& argc, char** argv, const char* flag, int fallback) {
  const size_t len = std::strlen(flag);
  int value = fallback;
  for (int i = 1; i < argc;) {
    if (std::strncmp(argv[i], flag, len) == 0 && argv[i][len] == '=') {
      value = std::atoi(argv[i] + len + 1);
      for (int j = i; j + 1 < argc; ++j) argv[j] = argv[j + 1];
      --argc;
    } else {
      ++i;
    }
  }
  return value;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  const int max_n = int_flag(argc, argv, "--max_n", 60);
  const int lagrange_max_n = int_flag(argc, argv, "--lagrange_max_n", 40);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;

  for (const Case& c : kCases) {
    if (c.n > max_n) continue;
    benchmark::RegisterBenchmark("derive_emit/jacobian", derive_and_emit, Derivation::kJacobian)
        ->Arg(c.n)
        ->ArgName("N")
        ->Iterations(c.jacobian_iterations)
        ->Unit(c.n >= 40 ? benchmark::kSecond : benchmark::kMillisecond);
  }
  for (const Case& c : kCases) {
    if (c.n > max_n || c.n > lagrange_max_n) continue;
    benchmark::RegisterBenchmark("derive_emit/lagrange", derive_and_emit, Derivation::kLagrange)
        ->Arg(c.n)
        ->ArgName("N")
        ->Iterations(c.lagrange_iterations)
        ->Unit(c.n >= 20 ? benchmark::kSecond : benchmark::kMillisecond);
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
