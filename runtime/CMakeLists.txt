# libbiodyn: everything downstream of the generated kernels. Needs Eigen only.
add_library(biodyn_runtime STATIC
  src/model.cpp
  src/dynamics.cpp
  src/io.cpp)
add_library(biodyn::runtime ALIAS biodyn_runtime)
target_include_directories(biodyn_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(biodyn_runtime PUBLIC Eigen3::Eigen)
target_compile_features(biodyn_runtime PUBLIC cxx_std_20)
