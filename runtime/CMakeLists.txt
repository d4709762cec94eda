# libbiodyn: everything downstream of the generated kernels (models,
# dynamics, simulation, input schedules, output files and their units). Needs
# Eigen (public), SUNDIALS' CVODE, SuiteSparse (CHOLMOD, KLU), biodyn::input
# (yaml-cpp) and libdl for models compiled at run time
# (cmake/biodynDependencies.cmake); it starts gnuplot for plots and a compiler
# and biodyn-gen for model files loaded at run time.
add_library(biodyn_runtime STATIC
  src/model.cpp
  src/dynamics.cpp
  src/drawing.cpp
  src/io.cpp
  src/simulate.cpp
  src/sparse.cpp
  src/load_model.cpp
  src/check.cpp
  src/schedule_file.cpp
  src/units.cpp
  src/muscle.cpp)
add_library(biodyn::runtime ALIAS biodyn_runtime)
set_target_properties(biodyn_runtime PROPERTIES EXPORT_NAME runtime)
target_include_directories(biodyn_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(biodyn_runtime PUBLIC Eigen3::Eigen biodyn::input
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunnonlinsolfixedpoint_shared
          biodyn::suitesparse ${CMAKE_DL_LIBS})
target_compile_features(biodyn_runtime PUBLIC cxx_std_20)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12)
  # GCC 12 misreads Eigen's aligned_free (Eigen/src/Core/util/Memory.h) inlined
  # into a Model's copy in dynamics.cpp as a use after free: a false positive,
  # silenced for that file only.
  set_source_files_properties(src/dynamics.cpp PROPERTIES COMPILE_OPTIONS -Wno-use-after-free)
endif()

# Models at run time (src/load_model.cpp) compile kernels with this build's
# compiler and flags, and run this build's generator (or the installed one).
string(TOUPPER "${CMAKE_BUILD_TYPE}" build_type)
set(kernel_flags "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${build_type}} -std=c++20 -fPIC -shared -fno-math-errno -fvisibility=hidden -Wl,-Bsymbolic")
string(REGEX REPLACE "[\\\"]" "" kernel_flags "${kernel_flags}")
if(TARGET biodyn::biodyn-gen)
  set(built_generator "$<TARGET_FILE:biodyn::biodyn-gen>")
endif()
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/config/load_model_config.hpp CONTENT
"// Made by runtime/CMakeLists.txt: how this build compiles a model file's kernels.
#pragma once
namespace biodyn::config {
inline constexpr const char* kVersion = \"${PROJECT_VERSION}\";
inline constexpr const char* kBuiltGenerator = \"${built_generator}\";
inline constexpr const char* kBuiltIncludeDir = \"${CMAKE_CURRENT_SOURCE_DIR}/include\";
inline constexpr const char* kInstalledGenerator = \"${CMAKE_INSTALL_FULL_BINDIR}/biodyn-gen\";
inline constexpr const char* kInstalledIncludeDir = \"${CMAKE_INSTALL_FULL_INCLUDEDIR}\";
inline constexpr const char* kBuiltModelsDir = \"${PROJECT_SOURCE_DIR}/models\";
inline constexpr const char* kInstalledModelsDir = \"${CMAKE_INSTALL_FULL_DATADIR}/biodyn/models\";
inline constexpr const char* kCompiler = \"${CMAKE_CXX_COMPILER}\";
inline constexpr const char* kCompilerVersion = \"${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}\";
inline constexpr const char* kFlags = \"${kernel_flags}\";
}  // namespace biodyn::config
")
target_include_directories(biodyn_runtime PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/config)
