# The dependencies of biodyn's libraries, as imported targets: one list for
# building biodyn (biodyn_find_dependencies(find_package REQUIRED)) and for
# its installed package (biodynConfig.cmake: biodyn_find_dependencies(
# find_dependency)), so a consumer of biodyn::runtime and biodyn::optimize
# finds the same ones and writes no include paths.
#   Eigen3::Eigen                      (public: in biodyn's headers)
#   SUNDIALS::cvode_shared, arkode_shared, ... (the integrators)
#   biodyn::suitesparse                (KLU, CHOLMOD, SPQR: Debian ships no CMake package)
#   PkgConfig::IPOPT, yaml-cpp         (optimize)
include_guard(GLOBAL)

macro(biodyn_find_dependencies find)
  cmake_language(CALL ${find} Eigen3 3.3 NO_MODULE ${ARGN})
  cmake_language(CALL ${find} SUNDIALS 6 ${ARGN})
  cmake_language(CALL ${find} yaml-cpp ${ARGN})
  cmake_language(CALL ${find} PkgConfig ${ARGN})
  if(NOT TARGET PkgConfig::IPOPT)
    pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET GLOBAL ipopt)
  endif()
  # SuiteSparse (libsuitesparse-dev) has no CMake package on Debian 12.
  if(NOT TARGET biodyn::suitesparse)
    find_path(BIODYN_SUITESPARSE_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse REQUIRED)
    set(_biodyn_suitesparse_libraries "")
    foreach(_biodyn_lib klu cholmod spqr suitesparseconfig)
      find_library(BIODYN_SUITESPARSE_${_biodyn_lib} ${_biodyn_lib} REQUIRED)
      list(APPEND _biodyn_suitesparse_libraries ${BIODYN_SUITESPARSE_${_biodyn_lib}})
    endforeach()
    add_library(biodyn::suitesparse INTERFACE IMPORTED GLOBAL)
    set_target_properties(biodyn::suitesparse PROPERTIES
      INTERFACE_INCLUDE_DIRECTORIES ${BIODYN_SUITESPARSE_INCLUDE_DIR}
      INTERFACE_LINK_LIBRARIES "${_biodyn_suitesparse_libraries}")
  endif()
endmacro()
