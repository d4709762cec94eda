# libbiodyn_optimize: direct-collocation optimal control with Ipopt, on top
# of the runtime, and its problem files (read through biodyn::input). Ipopt:
# cmake/biodynDependencies.cmake.
add_library(biodyn_optimize STATIC
  src/transcription.cpp
  src/muscle_collocation.cpp
  src/optimal_control.cpp
  src/problem_file.cpp
  src/replay.cpp)
add_library(biodyn::optimize ALIAS biodyn_optimize)
set_target_properties(biodyn_optimize PROPERTIES EXPORT_NAME optimize)
target_include_directories(biodyn_optimize PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(biodyn_optimize PUBLIC biodyn::runtime PRIVATE PkgConfig::IPOPT)
