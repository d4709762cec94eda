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

# biodyn against Simbody on pendulum_chain_N (bench/compare.sh). Opt-in:
# the large chains are generated and compiled only for this benchmark
# (g++ -O2 needs about 150 s and 2.3 GB of memory for the kernels of
# pendulum_chain_60), never in the default build and tests.
#   -DBIODYN_BENCH_CHAINS="5;10;20;40;60"   chain sizes (empty: off)
#   needs the generator and Simbody (Debian libsimbody-dev)
set(BIODYN_BENCH_CHAINS "" CACHE STRING "pendulum_chain_N sizes for simbody_bench (empty: not built)")
if(BIODYN_BENCH_CHAINS)
  if(NOT TARGET biodyn-gen)
    message(FATAL_ERROR "BIODYN_BENCH_CHAINS needs the generator (BIODYN_BUILD_GENERATOR=ON)")
  endif()
  find_package(Simbody REQUIRED)
  foreach(n IN LISTS BIODYN_BENCH_CHAINS)
    set(name pendulum_chain_${n})
    set(file ${BIODYN_ROOT}/models/${name}.yaml)
    if(NOT EXISTS ${file})
      set(file ${CMAKE_CURRENT_BINARY_DIR}/models/${name}.yaml)
      add_custom_command(OUTPUT ${file} COMMAND biodyn-gen chain ${n} --out ${file} DEPENDS biodyn-gen
                         COMMENT "biodyn-gen chain ${n}" VERBATIM)
    endif()
    biodyn_add_model(${name} ${file})
  endforeach()
  biodyn_model_registry(biodyn_bench_chains)
  # Simbody 3.7's headers do not compile as C++20: its part is C++17.
  add_library(biodyn_simbody_chain STATIC simbody_chain.cpp)
  set_target_properties(biodyn_simbody_chain PROPERTIES CXX_STANDARD 17)
  # Debian builds Simbody without NDEBUG, and its headers have members under
  # #ifndef NDEBUG: with our Release -DNDEBUG the class layouts differ (crash).
  target_compile_options(biodyn_simbody_chain PRIVATE -UNDEBUG)
  target_include_directories(biodyn_simbody_chain PRIVATE ${Simbody_INCLUDE_DIR})
  target_link_libraries(biodyn_simbody_chain PUBLIC ${Simbody_LIBRARIES})
  add_executable(simbody_bench simbody_bench.cpp)
  target_link_libraries(simbody_bench PRIVATE biodyn_bench_chains biodyn_simbody_chain benchmark::benchmark)
endif()
