# biodyn_add_model(NAME FILE)
#   Generates the kernels of the model file FILE into the build tree (or
#   the folder given as a third argument) whenever
#   the file or the generator changes, compiles them into the static library
#   biodyn_model_NAME and adds them to the next model registry. The kernels'
#   folder is an include directory of biodyn_model_NAME only (code that
#   includes NAME.hpp links that target; a registry links it privately), so
#   adding or changing one model rebuilds its kernels, the registry and the
#   links, nothing else.
#   Without the generator (BIODYN_BUILD_GENERATOR=OFF, no GiNaC) the committed
#   copies in generated/NAME are compiled instead. The generator is the target
#   biodyn::biodyn-gen: built here, or the installed one (find_package(biodyn)).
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

# In the source tree this file is cmake/BiodynModels.cmake; installed, it sits
# in lib/cmake/biodyn beside a copy of the registry's lookup source.
if(EXISTS ${CMAKE_CURRENT_LIST_DIR}/registry.cpp)
  set(BIODYN_REGISTRY_SOURCE ${CMAKE_CURRENT_LIST_DIR}/registry.cpp CACHE INTERNAL "the registry's lookup")
else()
  get_filename_component(BIODYN_ROOT ${CMAKE_CURRENT_LIST_DIR}/.. ABSOLUTE)
  set(BIODYN_ROOT ${BIODYN_ROOT} CACHE INTERNAL "biodyn's source tree")
  set(BIODYN_GENERATED_DIR ${BIODYN_ROOT}/generated CACHE INTERNAL "committed kernels")
  set(BIODYN_REGISTRY_SOURCE ${BIODYN_ROOT}/runtime/src/registry.cpp CACHE INTERNAL "the registry's lookup")
endif()

function(biodyn_add_model name file)
  get_property(generated GLOBAL PROPERTY BIODYN_GENERATED_NAMES)
  if(TARGET biodyn::biodyn-gen)
    set(dir ${CMAKE_BINARY_DIR}/generated/${name})
    if(ARGC GREATER 2)  # another folder for the kernels (made models)
      set(dir ${ARGV2}/${name})
    endif()
  else()
    set(dir ${BIODYN_GENERATED_DIR}/${name})
    if(NOT EXISTS ${dir}/${name}.cpp)
      message(FATAL_ERROR "biodyn_add_model(${name}): no generator (GiNaC, yaml-cpp) and no committed kernels in ${dir}")
    endif()
  endif()
  if(NOT name IN_LIST generated)
    set_property(GLOBAL APPEND PROPERTY BIODYN_GENERATED_NAMES ${name})
    if(TARGET biodyn::biodyn-gen)
      add_custom_command(
        OUTPUT ${dir}/${name}.hpp ${dir}/${name}.cpp
        COMMAND biodyn::biodyn-gen ${file} --out ${dir} --expect-name ${name} --quiet
        DEPENDS ${file} $<TARGET_FILE:biodyn::biodyn-gen>
        COMMENT "biodyn-gen: ${name}"
        VERBATIM)
    endif()
    add_library(biodyn_model_${name} STATIC ${dir}/${name}.cpp)
    target_include_directories(biodyn_model_${name} INTERFACE ${dir})
    target_link_libraries(biodyn_model_${name} PUBLIC biodyn::runtime)
    # Kernels never read errno: without it the compiler may treat sin and cos as
    # pure, share them between expressions and pair them into sincos
    # (bench/simulate_bench: see docs/performance.md).
    if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
      target_compile_options(biodyn_model_${name} PRIVATE -fno-math-errno)
    endif()
  endif()
  set_property(GLOBAL APPEND PROPERTY BIODYN_MODELS ${name})
endfunction()

function(biodyn_add_made_model name)
  if(NOT TARGET biodyn::biodyn-gen)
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
    COMMAND biodyn::biodyn-gen ${args} --out ${file}
    DEPENDS $<TARGET_FILE:biodyn::biodyn-gen>
    COMMENT "biodyn-gen ${args}"
    VERBATIM)
  biodyn_add_model(${name} ${file} ${CMAKE_CURRENT_BINARY_DIR}/generated)
endfunction()

function(biodyn_model_registry target)
  get_property(names GLOBAL PROPERTY BIODYN_MODELS)
  # The table declares each model's info() itself: it includes no generated
  # header, so it needs no model's include folder.
  set(declarations "")
  set(entries "")
  set(libraries "")
  foreach(name IN LISTS names)
    string(APPEND declarations "namespace generated::${name} { const ModelInfo& info(); }\n")
    string(APPEND entries "      &generated::${name}::info(),\n")
    list(APPEND libraries biodyn_model_${name})
  endforeach()
  set(registry ${CMAKE_BINARY_DIR}/${target}_registry.cpp)
  file(CONFIGURE OUTPUT ${registry} CONTENT
"// Made by biodyn_model_registry(): the models this build links.
#include \"biodyn/registry.hpp\"

namespace biodyn {

${declarations}
std::span<const ModelInfo* const> registered_models() {
  static const ModelInfo* const kModels[] = {
${entries}  };
  return kModels;
}

}  // namespace biodyn
" @ONLY)
  add_library(${target} STATIC ${registry} ${BIODYN_REGISTRY_SOURCE})
  target_link_libraries(${target} PUBLIC biodyn::runtime PRIVATE ${libraries})
  if(NOT TARGET biodyn::models)
    add_library(biodyn::models ALIAS ${target})
  endif()
  set_property(GLOBAL PROPERTY BIODYN_REGISTERED_MODELS ${names})
  set_property(GLOBAL PROPERTY BIODYN_MODELS "")
endfunction()
