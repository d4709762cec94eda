cmake_minimum_required(VERSION 3.22)
project(biodyn VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)

option(BIODYN_BUILD_GENERATOR "Build biodyn-gen and regenerate kernels from the model files (needs GiNaC, yaml-cpp)" ON)
option(BIODYN_BUILD_TESTS "Build the tests" ON)
option(BIODYN_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(BIODYN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer, halting on the first report" OFF)
option(BIODYN_FUZZ "Also build the libFuzzer targets of tests/fuzz (needs clang; implies BIODYN_SANITIZE)" OFF)

add_compile_options(-Wall -Wextra)
if(BIODYN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BIODYN_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  set(BIODYN_SANITIZE ON)
endif()
if(BIODYN_SANITIZE)
  # Every report ends the program (a test that merely prints one fails).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()
if(BIODYN_FUZZ)
  # Coverage feedback for libFuzzer in every library a fuzz target reaches.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# The data path: model file -> generator -> generated kernels -> runtime -> CLI/examples.
if(BIODYN_BUILD_GENERATOR)
  add_subdirectory(generator)
endif()
include(BiodynModels)
add_subdirectory(runtime)
add_subdirectory(optimize)

# Every models/<name>.yaml is a model: dropping a file there adds it.
file(GLOB model_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/models/*.yaml)
foreach(file IN LISTS model_files)
  get_filename_component(name ${file} NAME_WE)
  biodyn_add_model(${name} ${file})
endforeach()
biodyn_model_registry(biodyn_models)

add_subdirectory(cli)
add_subdirectory(examples)

if(BIODYN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(tests/fuzz)  # fuzz targets (BIODYN_FUZZ) and their corpora replayed as tests
  if(BIODYN_SANITIZE)
    add_subdirectory(tests/sanitizer)  # the sanitizers must halt the test on a planted report
  endif()
endif()
if(BIODYN_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
