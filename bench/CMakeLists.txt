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

# The muscles' cost per right-hand side (tests/models/muscle_arm.yaml, in the
# tests' muscle registry).
if(TARGET biodyn_muscle_models)
  add_executable(muscle_bench muscle_bench.cpp)
  target_link_libraries(muscle_bench PRIVATE biodyn_muscle_models benchmark::benchmark)
endif()

# Muscle-driven optimal control (issue 15): solve time and activation phasing
# of a problem file (models/problems/*_muscles_*.yaml).
add_executable(muscle_optimize_bench muscle_optimize_bench.cpp)
target_link_libraries(muscle_optimize_bench PRIVATE biodyn::models biodyn::optimize)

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

# biodyn against Simbody and MuJoCo on pendulum_chain_N (bench/compare.sh). Opt-in:
# the large chains are generated and compiled only for this benchmark
# (g++ -O2 needs about 150 s and 2.3 GB of memory for the kernels of
# pendulum_chain_60), never in the default build and tests.
#   -DBIODYN_BENCH_CHAINS="5;10;20;40;60"   chain sizes (empty: off)
#   needs the generator, Simbody (Debian libsimbody-dev) and MuJoCo (libmujoco-dev)
set(BIODYN_BENCH_CHAINS "" CACHE STRING "pendulum_chain_N sizes for simbody_bench (empty: not built)")
if(BIODYN_BENCH_CHAINS)
  if(NOT TARGET biodyn-gen)
    message(FATAL_ERROR "BIODYN_BENCH_CHAINS needs the generator (BIODYN_BUILD_GENERATOR=ON)")
  endif()
  find_package(Simbody REQUIRED)
  foreach(n IN LISTS BIODYN_BENCH_CHAINS)
    set(name pendulum_chain_${n})
    if(EXISTS ${BIODYN_ROOT}/models/${name}.yaml)
      biodyn_add_model(${name} ${BIODYN_ROOT}/models/${name}.yaml)
    else()
      biodyn_add_made_model(${name})
    endif()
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
  # MuJoCo (Debian libmujoco-dev): the same chain with hinge joints. Found
  # by header and library: Debian's mujocoConfig.cmake names an include
  # folder of libqhull-dev, which MuJoCo's C API does not need.
  find_path(BIODYN_MUJOCO_INCLUDE mujoco/mujoco.h REQUIRED)
  find_library(BIODYN_MUJOCO_LIBRARY mujoco REQUIRED)
  add_library(biodyn_mujoco_chain STATIC mujoco_chain.cpp)
  target_include_directories(biodyn_mujoco_chain PRIVATE ${BIODYN_MUJOCO_INCLUDE})
  target_link_libraries(biodyn_mujoco_chain PUBLIC ${BIODYN_MUJOCO_LIBRARY})
  add_executable(simbody_bench simbody_bench.cpp)
  target_link_libraries(simbody_bench PRIVATE biodyn_bench_chains biodyn_simbody_chain biodyn_mujoco_chain
                                              benchmark::benchmark)
endif()
