# libbiodyn: everything downstream of the generated kernels. Needs Eigen only.
add_library(biodyn_runtime STATIC
  src/model.cpp
  src/dynamics.cpp
  src/drawing.cpp
  src/io.cpp
  src/simulate.cpp)
add_library(biodyn::runtime ALIAS biodyn_runtime)
target_include_directories(biodyn_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
find_package(SUNDIALS 6 REQUIRED)
target_link_libraries(biodyn_runtime PUBLIC Eigen3::Eigen
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunnonlinsolfixedpoint_shared)
target_compile_features(biodyn_runtime PUBLIC cxx_std_20)
