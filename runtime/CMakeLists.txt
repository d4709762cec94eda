# libbiodyn: everything downstream of the generated kernels. Needs Eigen only.
add_library(biodyn_runtime STATIC
  src/model.cpp
  src/dynamics.cpp
  src/drawing.cpp
  src/io.cpp
  src/simulate.cpp
  src/sparse.cpp)
add_library(biodyn::runtime ALIAS biodyn_runtime)
target_include_directories(biodyn_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
find_package(SUNDIALS 6 REQUIRED)
target_link_libraries(biodyn_runtime PUBLIC Eigen3::Eigen
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunnonlinsolfixedpoint_shared)
target_compile_features(biodyn_runtime PUBLIC cxx_std_20)

# SuiteSparse (libsuitesparse-dev): KLU, CHOLMOD, SPQR for the sparse path.
find_path(SUITESPARSE_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse REQUIRED)
foreach(lib klu cholmod spqr suitesparseconfig)
  find_library(SUITESPARSE_${lib} ${lib} REQUIRED)
  list(APPEND suitesparse_libraries ${SUITESPARSE_${lib}})
endforeach()
target_include_directories(biodyn_runtime PRIVATE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(biodyn_runtime PRIVATE ${suitesparse_libraries})
