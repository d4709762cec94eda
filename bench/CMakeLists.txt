# Benchmarks (Google Benchmark). Not tests: they measure and report, and never
# fail on timing. Run them with bench/run_benchmarks.sh.
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "biodyn: Google Benchmark not found (libbenchmark-dev); benchmarks not built")
  return()
endif()

# Generator: parse + derive + build_kernels + emit_model of pendulum_chain_N.
if(TARGET biodyn_gen_core)
  add_executable(derive_bench derive_bench.cpp)
  target_link_libraries(derive_bench PRIVATE biodyn_gen_core benchmark::benchmark)
endif()

# Runtime: generated kernels and the dynamics built on them, per registered model.
add_executable(kernel_bench kernel_bench.cpp)
target_link_libraries(kernel_bench PRIVATE biodyn::models benchmark::benchmark)

# Integration: one revolution, one drive (compared with SciPy by simulate_vs_scipy.py).
add_executable(simulate_bench simulate_bench.cpp)
target_link_libraries(simulate_bench PRIVATE biodyn::models benchmark::benchmark)
