cmake_minimum_required(VERSION 3.22)
project(biodyn VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# The build type is the parent's business when biodyn is a subproject.
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)

# As a subproject (add_subdirectory) biodyn builds its libraries, the
# generator and its models only, unless asked for more.
option(BIODYN_BUILD_GENERATOR "Build biodyn-gen and regenerate kernels from the model files (needs GiNaC, yaml-cpp)" ON)
set(BIODYN_GENERATOR "" CACHE FILEPATH "An existing biodyn-gen to use instead of building one")
option(BIODYN_BUILD_MODELS "Build the shipped models (models/*.yaml) into biodyn::models" ${PROJECT_IS_TOP_LEVEL})
option(BIODYN_BUILD_CLI "Build the biodyn command (with the analysis library)" ${PROJECT_IS_TOP_LEVEL})
option(BIODYN_BUILD_EXAMPLES "Build the example programs (the demo, one program per study)" ${PROJECT_IS_TOP_LEVEL})
option(BIODYN_BUILD_TESTS "Build the tests (needs the CLI)" ${PROJECT_IS_TOP_LEVEL})
option(BIODYN_BUILD_BENCHMARKS "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(BIODYN_INSTALL "Add biodyn's install rules (cmake --install)" ${PROJECT_IS_TOP_LEVEL})
# The Python module (python/): required, not optional, in a top-level build,
# so that the README's build and test commands always build and test it
# (scripts/install_deps.sh installs pybind11, NumPy and pytest).
option(BIODYN_BUILD_PYTHON "Build the Python module biodyn (needs pybind11-dev, python3-dev, python3-numpy)" ${PROJECT_IS_TOP_LEVEL})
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

include(biodynDependencies)
biodyn_find_dependencies(find_package REQUIRED)

# The data path: model file -> generator -> generated kernels -> runtime / analysis / optimize -> CLI, examples.
add_subdirectory(input)  # the reading layer of every input file (yaml-cpp only)
if(BIODYN_GENERATOR)
  add_executable(biodyn::biodyn-gen IMPORTED GLOBAL)
  set_target_properties(biodyn::biodyn-gen PROPERTIES IMPORTED_LOCATION ${BIODYN_GENERATOR})
elseif(BIODYN_BUILD_GENERATOR)
  add_subdirectory(generator)
  add_executable(biodyn::biodyn-gen ALIAS biodyn-gen)
endif()
include(BiodynModels)
add_subdirectory(runtime)
add_subdirectory(optimize)

# Every models/<name>.yaml is a model: dropping a file there adds it.
if(BIODYN_BUILD_MODELS OR BIODYN_BUILD_CLI OR BIODYN_BUILD_EXAMPLES OR BIODYN_BUILD_TESTS OR BIODYN_BUILD_BENCHMARKS)
  file(GLOB model_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/models/*.yaml)
  foreach(file IN LISTS model_files)
    get_filename_component(name ${file} NAME_WE)
    biodyn_add_model(${name} ${file})
  endforeach()
  biodyn_model_registry(biodyn_models)
endif()

if(BIODYN_BUILD_EXAMPLES OR BIODYN_BUILD_CLI OR BIODYN_BUILD_TESTS)
  add_subdirectory(analysis)  # the studies and their helpers, which the CLI runs
endif()
if(BIODYN_BUILD_CLI)
  add_subdirectory(cli)
endif()
if(BIODYN_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(BIODYN_BUILD_TESTS)
  if(NOT BIODYN_BUILD_CLI)
    message(FATAL_ERROR "BIODYN_BUILD_TESTS needs BIODYN_BUILD_CLI")
  endif()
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
# After the tests: python/ registers its pytest suites.
if(BIODYN_BUILD_PYTHON)
  if(NOT BIODYN_BUILD_CLI)
    message(FATAL_ERROR "BIODYN_BUILD_PYTHON needs BIODYN_BUILD_CLI (the schedule reader and the studies)")
  endif()
  add_subdirectory(python)
endif()

if(BIODYN_INSTALL)
  # The package: cmake --install puts the libraries, headers, biodyn-gen, the CLI
  # and lib/cmake/biodyn (biodynConfig.cmake, its version file, the imported
  # targets, BiodynModels.cmake) into the prefix (docs/architecture.md).
  set(install_targets biodyn_input biodyn_runtime biodyn_optimize)
  if(TARGET biodyn-gen)
    list(APPEND install_targets biodyn-gen)
  endif()
  install(TARGETS ${install_targets} EXPORT biodynTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  if(TARGET biodyn)
    install(TARGETS biodyn RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
  install(DIRECTORY input/include/ runtime/include/ optimize/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  # The shipped model files, for biodyn check's second derivation of a built-in model.
  install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/biodyn/models FILES_MATCHING PATTERN "*.yaml")
  set(package_dir ${CMAKE_INSTALL_LIBDIR}/cmake/biodyn)
  install(EXPORT biodynTargets NAMESPACE biodyn:: DESTINATION ${package_dir})
  include(CMakePackageConfigHelpers)
  configure_package_config_file(cmake/biodynConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/biodynConfig.cmake
                                INSTALL_DESTINATION ${package_dir})
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/biodynConfigVersion.cmake
                                   COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/biodynConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/biodynConfigVersion.cmake
                cmake/BiodynModels.cmake cmake/biodynDependencies.cmake runtime/src/registry.cpp
          DESTINATION ${package_dir})
endif()
