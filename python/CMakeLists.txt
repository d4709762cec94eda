# The Python module `biodyn` (issue 16): pybind11 bindings (_biodyn, src/)
# under a small pure-Python package (biodyn/), for Debian's /usr/bin/python3.
# The build tree's package is build/python/biodyn (PYTHONPATH=build/python);
# `cmake --install` puts it into PREFIX/BIODYN_PYTHON_INSTALL_DIR; the
# repository's pyproject.toml/setup.py builds it with this file for pip.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# The module is a shared library: the libraries it links are compiled as
# position-independent code (programs and tests linking them are unaffected).
set(pic_targets biodyn_input biodyn_runtime biodyn_optimize biodyn_models biodyn_analysis)
foreach(file IN LISTS model_files)
  get_filename_component(name ${file} NAME_WE)
  list(APPEND pic_targets biodyn_model_${name})
endforeach()
set_target_properties(${pic_targets} PROPERTIES POSITION_INDEPENDENT_CODE ON)

pybind11_add_module(biodyn_python MODULE NO_EXTRAS src/module.cpp)  # NO_EXTRAS: no -flto (its serial-LTRANS note in every build)
set_target_properties(biodyn_python PROPERTIES OUTPUT_NAME _biodyn
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/biodyn)
# Libraries only: the studies (biodyn::analysis), optimize (problem files,
# re-simulation), the models and the runtime they bring.
target_link_libraries(biodyn_python PRIVATE biodyn::analysis biodyn::optimize biodyn::models
                      nlohmann_json::nlohmann_json)

# The pure-Python part, copied beside the extension (configure_file reruns
# CMake when a file changes).
file(GLOB package_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/biodyn/*.py)
foreach(file IN LISTS package_files)
  get_filename_component(name ${file} NAME)
  configure_file(${file} ${CMAKE_CURRENT_BINARY_DIR}/biodyn/${name} COPYONLY)
endforeach()

if(BIODYN_INSTALL)
  # PREFIX/lib/python3.X/site-packages (the posix_prefix scheme of the
  # interpreter the module is built for).
  execute_process(COMMAND ${Python3_EXECUTABLE} -c
    "import os, sysconfig; print(os.path.relpath(sysconfig.get_path('platlib', 'posix_prefix', vars={'platbase': '/', 'base': '/'}), '/'))"
    OUTPUT_VARIABLE default_site OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(BIODYN_PYTHON_INSTALL_DIR ${default_site} CACHE STRING "Where cmake --install puts the Python package, under the prefix")
  install(TARGETS biodyn_python LIBRARY DESTINATION ${BIODYN_PYTHON_INSTALL_DIR}/biodyn)
  install(FILES ${package_files} DESTINATION ${BIODYN_PYTHON_INSTALL_DIR}/biodyn)
endif()

if(BIODYN_BUILD_TESTS)
  # The module's tests (python/tests, pytest; test_examples runs each example
  # script), from the build tree's package. The sanitizer build of
  # scripts/test.sh configures without the module (an ASan-instrumented
  # extension would need the interpreter to preload libasan).
  set(pytest_env "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}" "BIODYN_CLI=$<TARGET_FILE:biodyn>"
                 "BIODYN_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "BIODYN_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/test-cache"
                 "MPLBACKEND=Agg" "PYTHONDONTWRITEBYTECODE=1")
  foreach(suite api examples)
    add_test(NAME python_${suite}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_${suite}.py)
    set_tests_properties(python_${suite} PROPERTIES ENVIRONMENT "${pytest_env}")
  endforeach()
  # cmake --install into a temporary prefix and pip install --no-build-isolation
  # from the source tree, each then imported and used (minutes: long).
  add_test(NAME python_install
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_install.py)
  set_tests_properties(python_install PROPERTIES ENVIRONMENT "${pytest_env};BIODYN_BUILD_DIR=${CMAKE_BINARY_DIR};CMAKE_COMMAND=${CMAKE_COMMAND}"
                       LABELS long)
endif()
