# biodyn_input: the reading layer every input file goes through (model files
# in the generator, problem, schedule and sweep files, command-line numbers):
# YAML loading within limits, FILE:LINE:COL errors, key checks, numbers with
# deg and pi, names with "did you mean". Needs yaml-cpp only, so that the
# generator can use it as well as the runtime.
add_library(biodyn_input STATIC src/yaml.cpp src/number.cpp src/suggest.cpp)
add_library(biodyn::input ALIAS biodyn_input)
set_target_properties(biodyn_input PROPERTIES EXPORT_NAME input POSITION_INDEPENDENT_CODE ON)
target_include_directories(biodyn_input PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(biodyn_input PUBLIC yaml-cpp)
target_compile_features(biodyn_input PUBLIC cxx_std_20)
