# biodyn-gen: parse -> model -> derive -> eliminate -> emit. Needs GiNaC and
# yaml-cpp; nothing downstream of the generated kernels does.
find_package(PkgConfig REQUIRED)
pkg_check_modules(GINAC REQUIRED IMPORTED_TARGET ginac)
find_package(yaml-cpp REQUIRED)

add_library(biodyn_gen_core STATIC
  src/parse.cpp
  src/model.cpp
  src/derive.cpp
  src/eliminate.cpp
  src/derivatives.cpp
  src/cse.cpp
  src/emit.cpp
  src/chain.cpp
  src/ladder.cpp
  src/sparsity.cpp
  src/split.cpp)
target_include_directories(biodyn_gen_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
# emit.cpp writes the kernel ABI version of biodyn/model_info.hpp.
set_source_files_properties(src/emit.cpp PROPERTIES INCLUDE_DIRECTORIES ${PROJECT_SOURCE_DIR}/runtime/include)
target_link_libraries(biodyn_gen_core PUBLIC PkgConfig::GINAC biodyn::input)

add_executable(biodyn-gen src/main.cpp)
target_link_libraries(biodyn-gen PRIVATE biodyn_gen_core)
target_compile_definitions(biodyn-gen PRIVATE BIODYN_VERSION="${PROJECT_VERSION}")
