# Fuzz targets: the model reader and generator front end, the problem-file,
# schedule and sweep readers. Each target is built twice:
#  - fuzz_NAME (only with BIODYN_FUZZ, clang): a libFuzzer program, run for a
#    bounded time by scripts/fuzz.sh under AddressSanitizer and UBSan;
#  - replay_NAME (every build): the same target over the committed seed
#    corpus (corpus/NAME) and the inputs of past findings (regressions/NAME),
#    registered as the test fuzz_replay_NAME, so a finding stays fixed.
set(fuzz_dir ${CMAKE_CURRENT_SOURCE_DIR})

function(biodyn_fuzz_target name)
  if(BIODYN_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
  add_executable(replay_${name} fuzz_${name}.cpp replay_main.cpp)
  target_link_libraries(replay_${name} PRIVATE ${ARGN})
  set(inputs ${fuzz_dir}/corpus/${name})
  if(EXISTS ${fuzz_dir}/regressions/${name})
    list(APPEND inputs ${fuzz_dir}/regressions/${name})
  endif()
  add_test(NAME fuzz_replay_${name} COMMAND replay_${name} ${inputs})
endfunction()

if(TARGET biodyn_gen_core)
  biodyn_fuzz_target(model biodyn_gen_core)
endif()
biodyn_fuzz_target(problem biodyn::optimize biodyn::models)
biodyn_fuzz_target(schedule biodyn::runtime biodyn::models)
biodyn_fuzz_target(sweep biodyn_cli biodyn::analysis)
