# One <unit>_test.cpp per unit (GoogleTest), plus end-to-end CLI checks.
find_package(GTest REQUIRED)
include(GoogleTest)

# biodyn_add_test(NAME LIBRARIES...): builds NAME.cpp and registers its tests.
# Tests of a NAME listed in BIODYN_LONG_TESTS get the label `long`.
function(biodyn_add_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE BIODYN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set(labels "")
  if(name IN_LIST BIODYN_LONG_TESTS)
    set(labels long)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${labels}")
endfunction()

# The label `long`: tests of a minute or more of CPU in the Release build, or
# that build and install whole projects. scripts/test.sh runs them in the
# Release suite and leaves them out of the sanitizer suite (CI's time); the
# code they reach is run under the sanitizers by the shorter tests.
set(BIODYN_LONG_TESTS
  study_ankle_feedback_learning_test study_learning_test figures_test load_model_test
  cli_load_model cli_check consumer_install consumer_subdirectory cli_flagships cli_outputs cli_vocabulary_studies
  optimize_checker_test)

biodyn_add_test(dynamics_test biodyn::models)
biodyn_add_test(check_test biodyn::models)
biodyn_add_test(api_test biodyn::models)
biodyn_add_test(allocation_test biodyn::models)
biodyn_add_test(io_test biodyn::runtime)
find_package(nlohmann_json 3 REQUIRED)
biodyn_add_test(units_test biodyn::models nlohmann_json::nlohmann_json)
biodyn_add_test(input_test biodyn::input)
biodyn_add_test(simulate_test biodyn::models)
biodyn_add_test(derivative_kernels_test biodyn::models)
biodyn_add_test(constraint_forces_test biodyn::models)
biodyn_add_test(optimize_test biodyn::models biodyn::optimize)
# The De Groote 2016 curves against an independent implementation; muscles in
# the collocation.
biodyn_add_test(muscle_curves_test biodyn::runtime)
biodyn_add_test(optimize_muscles_test biodyn::models biodyn::optimize)
biodyn_add_test(optimize_checker_test biodyn::models biodyn::optimize)
# Models at run time (needs the generator): compiles kernels, seconds per test.
if(TARGET biodyn::biodyn-gen)
  biodyn_add_test(load_model_test biodyn::models)
  add_test(NAME cli_load_model COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_load_model.sh
                                       $<TARGET_FILE:biodyn> ${CMAKE_CXX_COMPILER})
  # biodyn check on every shipped and test model (compiles each second derivation).
  add_test(NAME cli_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_check.sh $<TARGET_FILE:biodyn>)
endif()
# biodyn as a package: tests/consumer (its own model) built against biodyn
# installed into a temporary prefix (find_package), and as a subproject.
if(TARGET biodyn-gen)
  foreach(route install subdirectory)
    add_test(NAME consumer_${route}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/check_consumer.sh ${route} ${PROJECT_SOURCE_DIR}
                     ${CMAKE_BINARY_DIR} ${CMAKE_COMMAND} $<TARGET_FILE:biodyn-gen>)
  endforeach()
endif()
biodyn_add_test(finite_test biodyn::analysis)  # nlohmann::json comes with the analysis library
# The studies' tests: tests/study_<name>_test.cpp for analysis/studies/<name>.cpp.
file(GLOB study_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/study_*_test.cpp)
foreach(source IN LISTS study_tests)
  get_filename_component(name ${source} NAME_WE)
  biodyn_add_test(${name} biodyn::analysis)
endforeach()
# The published figures of README.md, docs/results.md and docs/studies/ at the stated strength.
biodyn_add_test(figures_test biodyn::analysis)
if(TARGET biodyn_gen_core)
  biodyn_add_test(generator_test biodyn_gen_core)
  biodyn_add_test(derivatives_test biodyn_gen_core Eigen3::Eigen)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bad_models/CMakeLists.txt)
    add_subdirectory(bad_models)
  endif()
endif()

# Independent check: a SymPy derivation of the spec against `biodyn eval`.
# Always registered: without /usr/bin/python3 (or without numpy, scipy,
# sympy, which scripts/install_deps.sh installs) these tests fail, they do
# not vanish.
# They call the Python module (python/) directly when it is built
# (--module), else `biodyn eval --json`; independent_sympy_cli_four_bar
# keeps the CLI's route checked too.
set(DEBIAN_PYTHON /usr/bin/python3)
if(BIODYN_BUILD_PYTHON)
  set(eval_route --module)
else()
  set(eval_route --biodyn $<TARGET_FILE:biodyn>)
endif()
foreach(model rowing_legs four_bar pendulum_chain_1 pendulum_chain_2 pendulum_chain_10 bicycle_1dof bicycle_3dof)
  add_test(NAME independent_sympy_${model}
           COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/independent/check_eval.py
                   ${eval_route} --model ${model} --states 40)
endforeach()
foreach(case "bicycle_1dof;recumbent" "bicycle_3dof;recumbent" "bicycle_3dof;raised")
  list(GET case 0 model)
  list(GET case 1 preset)
  add_test(NAME independent_sympy_${model}_${preset}
           COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/independent/check_eval.py
                   ${eval_route} --model ${model} --preset ${preset} --states 30)
endforeach()
if(BIODYN_BUILD_PYTHON)
  add_test(NAME independent_sympy_cli_four_bar
           COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/independent/check_eval.py
                   --biodyn $<TARGET_FILE:biodyn> --model four_bar --states 20)
  get_property(registered DIRECTORY PROPERTY TESTS)
  foreach(test IN LISTS registered)
    if(test MATCHES "^independent_sympy_")
      set_tests_properties(${test} PROPERTIES ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python")
    endif()
  endforeach()
endif()

# --version, every command's --help, deg and pi on the command line, "did you mean".
add_test(NAME cli_help COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_help.sh $<TARGET_FILE:biodyn>
         $<TARGET_FILE:biodyn::biodyn-gen> ${PROJECT_VERSION})
add_test(NAME cli_end_to_end COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_cli.sh $<TARGET_FILE:biodyn>)
# Outputs: hostile paths, names leaving their folder, limits, partial files,
# kills (no temporaries, no orphans), one sweep per folder.
add_test(NAME cli_outputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_outputs.sh $<TARGET_FILE:biodyn>)
# Bad problem, schedule and sweep files and command lines: one line each, in
# the format (bad_inputs/expected.txt).
add_test(NAME cli_bad_inputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_bad_inputs.sh $<TARGET_FILE:biodyn>)
# Honest results: --repeat, statuses of Ipopt and NLopt, failed results exit 1.
add_test(NAME cli_results COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_results.sh $<TARGET_FILE:biodyn>)
# Sweeps: kill and resume, shards merged, bad sweep files.
add_test(NAME cli_sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_sweep.sh $<TARGET_FILE:biodyn>
                                 ${PROJECT_SOURCE_DIR}/examples/sweeps)
# Every problem file of models/problems/ solved, against independent references.
add_test(NAME cli_flagships COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_flagships.sh $<TARGET_FILE:biodyn>
                                    ${PROJECT_SOURCE_DIR})
# The figures of docs/results.md from `biodyn eval` and the demo (examples/rowing_sweep).
add_test(NAME cli_figures COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_figures.sh $<TARGET_FILE:biodyn>
                                  $<TARGET_FILE:rowing_sweep>)
# The output vocabulary (docs/outputs.md) over every command's JSON and CSV,
# and over every study's (cli_vocabulary_studies: minutes, label long).
add_test(NAME cli_vocabulary COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_vocabulary.py
                                     --biodyn $<TARGET_FILE:biodyn> --source ${PROJECT_SOURCE_DIR}
                                     --demo $<TARGET_FILE:rowing_sweep>)
add_test(NAME cli_vocabulary_studies COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_vocabulary.py
                                             --biodyn $<TARGET_FILE:biodyn> --source ${PROJECT_SOURCE_DIR} --part studies)
# Finite in, finite out: parameter overrides checked, non-finite results refused.
add_test(NAME cli_finite COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_finite.sh $<TARGET_FILE:biodyn>)
add_test(NAME cli_constraint_forces COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_constraint_forces.sh $<TARGET_FILE:biodyn>)

# The committed kernels in generated/ must be what the generator emits now
# (the build regenerates them into the build tree from the model files).
if(TARGET biodyn-gen)
  get_property(models GLOBAL PROPERTY BIODYN_REGISTERED_MODELS)
  foreach(model IN LISTS models)
    add_test(NAME generated_up_to_date_${model}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_generated.sh
                     ${CMAKE_BINARY_DIR}/generated/${model} ${PROJECT_SOURCE_DIR}/generated/${model})
  endforeach()
  foreach(n 1 2 10)
    add_test(NAME chain_model_file_up_to_date_${n}
             COMMAND bash -c "diff <($<TARGET_FILE:biodyn-gen> chain ${n}) ${PROJECT_SOURCE_DIR}/models/pendulum_chain_${n}.yaml")
  endforeach()
  add_test(NAME generator_deterministic
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_deterministic.sh $<TARGET_FILE:biodyn-gen>
                   ${PROJECT_SOURCE_DIR}/models)
endif()

# Large models for the sparse path (issue 6), made by biodyn-gen in the build
# tree (not shipped in models/): a 40-link chain with split kernels and the
# loop ladders without reduced kernels. Their own registry, so this comes
# after the generated_up_to_date tests of the shipped models.
if(TARGET biodyn-gen)
  foreach(model pendulum_chain_40 loop_ladder_6 loop_ladder_bodies_6)
    biodyn_add_made_model(${model})
  endforeach()
  biodyn_model_registry(biodyn_scale_models)
  biodyn_add_test(sparse_test biodyn_scale_models)
  # The allocation test again, over these models (the ladders have no reduced kernels).
  add_executable(allocation_scale_test allocation_test.cpp)
  target_link_libraries(allocation_scale_test PRIVATE biodyn_scale_models GTest::gtest_main)
  gtest_discover_tests(allocation_scale_test DISCOVERY_TIMEOUT 60 TEST_PREFIX scale.)
endif()

# Muscles (issue 15): a small muscle-driven arm (tests/models/muscle_arm.yaml)
# in its own registry.
if(TARGET biodyn-gen)
  biodyn_add_model(muscle_arm ${CMAKE_CURRENT_SOURCE_DIR}/models/muscle_arm.yaml)
  biodyn_model_registry(biodyn_muscle_models)
  biodyn_add_test(muscle_test biodyn_muscle_models)
  add_test(NAME cli_muscles COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_muscles.sh $<TARGET_FILE:biodyn>)
endif()

# The label `long` on the tests registered by add_test (see BIODYN_LONG_TESTS).
get_property(registered DIRECTORY PROPERTY TESTS)
foreach(test IN LISTS registered)
  if(test IN_LIST BIODYN_LONG_TESTS OR test MATCHES "^independent_sympy_")
    set_tests_properties(${test} PROPERTIES LABELS long)
  endif()
endforeach()
