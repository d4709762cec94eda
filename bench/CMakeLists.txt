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

# The dense-sparse crossover (issue 6): kernel_bench over large chains and
# ladders made by biodyn-gen. Off by default (compiling the models takes
# minutes); bench/run_scaling.sh turns it on.
option(BIODYN_BENCH_SCALE_MODELS "Build scale_bench over large generated models" OFF)
set(BIODYN_BENCH_SCALE_MODEL_LIST
    "pendulum_chain_5;pendulum_chain_10;pendulum_chain_20;pendulum_chain_40;loop_ladder_2;loop_ladder_4;loop_ladder_8;loop_ladder_16;loop_ladder_32;loop_ladder_bodies_2;loop_ladder_bodies_4;loop_ladder_bodies_8;loop_ladder_bodies_16;loop_ladder_bodies_32;loop_ladder_bodies_60"
    CACHE STRING "Models of scale_bench")
if(BIODYN_BENCH_SCALE_MODELS AND TARGET biodyn-gen)
  foreach(model IN LISTS BIODYN_BENCH_SCALE_MODEL_LIST)
    biodyn_add_made_model(${model})
  endforeach()
  biodyn_model_registry(biodyn_bench_scale_models)
  add_executable(scale_bench kernel_bench.cpp)
  target_link_libraries(scale_bench PRIVATE biodyn_bench_scale_models benchmark::benchmark)
endif()
