# biodyn_add_model(NAME FILE)
#   Generates the kernels of the model file FILE into the build tree (or
#   the folder given as a third argument) whenever
#   the file or the generator changes, and adds them to the model registry.
#   Without the generator (BIODYN_BUILD_GENERATOR=OFF, no GiNaC) the committed
#   copies in generated/NAME are compiled instead.
#
# biodyn_add_made_model(NAME)
#   A model whose file biodyn-gen writes (pendulum_chain_N, loop_ladder_N,
#   loop_ladder_bodies_N): the file is made in the build tree, then added as
#   with biodyn_add_model. For tests and benchmarks of large models that are
#   not shipped in models/; needs the generator (does nothing without it).
#
# biodyn_model_registry(TARGET)
#   Makes the static library TARGET holding the models added since the last
#   call and their registry table, biodyn::registered_models(). A program
#   links exactly one registry library. The first one is biodyn::models.
#   A model may be added to several registries; it is generated once.
include_guard(GLOBAL)

get_filename_component(BIODYN_ROOT ${CMAKE_CURRENT_LIST_DIR}/.. ABSOLUTE)
set(BIODYN_ROOT ${BIODYN_ROOT} CACHE INTERNAL "biodyn's source tree")
set(BIODYN_GENERATED_DIR ${BIODYN_ROOT}/generated CACHE INTERNAL "committed kernels")

function(biodyn_add_model name file)
  get_property(generated GLOBAL PROPERTY BIODYN_GENERATED_NAMES)
  if(TARGET biodyn-gen)
    set(dir ${CMAKE_BINARY_DIR}/generated/${name})
    if(ARGC GREATER 2)  # another folder for the kernels (made models)
      set(dir ${ARGV2}/${name})
    endif()
  endif()
  if(TARGET biodyn-gen AND NOT name IN_LIST generated)
    set_property(GLOBAL APPEND PROPERTY BIODYN_GENERATED_NAMES ${name})
    add_custom_command(
      OUTPUT ${dir}/${name}.hpp ${dir}/${name}.cpp
      COMMAND biodyn-gen ${file} --out ${dir} --expect-name ${name} --quiet
      DEPENDS ${file} biodyn-gen
      COMMENT "biodyn-gen: ${name}"
      VERBATIM)
  elseif(NOT TARGET biodyn-gen)
    set(dir ${BIODYN_GENERATED_DIR}/${name})
    if(NOT EXISTS ${dir}/${name}.cpp)
      message(FATAL_ERROR "biodyn_add_model(${name}): no generator (GiNaC, yaml-cpp) and no committed kernels in ${dir}")
    endif()
  endif()
  set_property(GLOBAL APPEND PROPERTY BIODYN_MODELS ${name})
  set_property(GLOBAL APPEND PROPERTY BIODYN_MODEL_SOURCES ${dir}/${name}.cpp)
  set_property(GLOBAL APPEND PROPERTY BIODYN_MODEL_DIRS ${dir})
  set_property(GLOBAL APPEND PROPERTY BIODYN_MODEL_FILES ${file})
endfunction()

function(biodyn_add_made_model name)
  if(NOT TARGET biodyn-gen)
    return()
  endif()
  if(name MATCHES "^pendulum_chain_([0-9]+)$")
    set(args chain ${CMAKE_MATCH_1})
  elseif(name MATCHES "^loop_ladder_bodies_([0-9]+)$")
    set(args ladder ${CMAKE_MATCH_1} --bodies)
  elseif(name MATCHES "^loop_ladder_([0-9]+)$")
    set(args ladder ${CMAKE_MATCH_1})
  else()
    message(FATAL_ERROR "biodyn_add_made_model(${name}): not a model biodyn-gen makes")
  endif()
  set(file ${CMAKE_CURRENT_BINARY_DIR}/models/${name}.yaml)
  get_property(generated GLOBAL PROPERTY BIODYN_GENERATED_NAMES)
  if(name IN_LIST generated)  # made already (another benchmark's registry)
    biodyn_add_model(${name} ${file} ${CMAKE_CURRENT_BINARY_DIR}/generated)
    return()
  endif()
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/models)
  add_custom_command(
    OUTPUT ${file}
    COMMAND biodyn-gen ${args} --out ${file}
    DEPENDS biodyn-gen
    COMMENT "biodyn-gen ${args}"
    VERBATIM)
  biodyn_add_model(${name} ${file} ${CMAKE_CURRENT_BINARY_DIR}/generated)
endfunction()

function(biodyn_model_registry target)
  get_property(names GLOBAL PROPERTY BIODYN_MODELS)
  get_property(sources GLOBAL PROPERTY BIODYN_MODEL_SOURCES)
  get_property(dirs GLOBAL PROPERTY BIODYN_MODEL_DIRS)
  set(includes "")
  set(entries "")
  foreach(name IN LISTS names)
    string(APPEND includes "#include \"${name}.hpp\"\n")
    string(APPEND entries "      &biodyn::generated::${name}::info(),\n")
  endforeach()
  set(registry ${CMAKE_BINARY_DIR}/${target}_registry.cpp)
  file(CONFIGURE OUTPUT ${registry} CONTENT
"// Made by biodyn_model_registry(): the models this build links.
#include \"biodyn/registry.hpp\"
${includes}
namespace biodyn {

std::span<const ModelInfo* const> registered_models() {
  static const ModelInfo* const kModels[] = {
${entries}  };
  return kModels;
}

}  // namespace biodyn
" @ONLY)
  add_library(${target} STATIC ${sources} ${registry} ${BIODYN_ROOT}/runtime/src/registry.cpp)
  target_include_directories(${target} PUBLIC ${dirs})
  target_link_libraries(${target} PUBLIC biodyn::runtime)
  # Kernels never read errno: without it the compiler may treat sin and cos as
  # pure, share them between expressions and pair them into sincos
  # (bench/simulate_bench: see docs/performance.md).
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    set_source_files_properties(${sources} PROPERTIES COMPILE_OPTIONS -fno-math-errno)
  endif()
  if(NOT TARGET biodyn::models)
    add_library(biodyn::models ALIAS ${target})
  endif()
  set_property(GLOBAL PROPERTY BIODYN_REGISTERED_MODELS ${names})
  foreach(list BIODYN_MODELS BIODYN_MODEL_SOURCES BIODYN_MODEL_DIRS BIODYN_MODEL_FILES)
    set_property(GLOBAL PROPERTY ${list} "")
  endforeach()
endfunction()
