# libbiodyn_optimize: direct-collocation optimal control with Ipopt, on top
# of the runtime (problem files are read by the CLI).
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(yaml-cpp REQUIRED)
add_library(biodyn_optimize STATIC
  src/transcription.cpp
  src/optimal_control.cpp
  src/problem_file.cpp
  src/yaml_input.cpp)
add_library(biodyn::optimize ALIAS biodyn_optimize)
target_include_directories(biodyn_optimize PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(biodyn_optimize PUBLIC biodyn::runtime PUBLIC yaml-cpp PRIVATE PkgConfig::IPOPT)
