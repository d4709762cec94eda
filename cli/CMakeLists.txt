find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)  # input schedules, problem and sweep files
# The commands without main(), so that the fuzz targets (tests/fuzz) can call
# the sweep reader. OBJECT: its objects go into each program.
add_library(biodyn_cli OBJECT options.cpp help.cpp inspect.cpp simulate.cpp study.cpp optimize.cpp sweep.cpp check.cpp)
target_include_directories(biodyn_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
set_source_files_properties(help.cpp PROPERTIES COMPILE_DEFINITIONS BIODYN_VERSION="${PROJECT_VERSION}")
target_link_libraries(biodyn_cli PUBLIC biodyn::models biodyn::analysis biodyn::optimize nlohmann_json::nlohmann_json yaml-cpp)
add_executable(biodyn main.cpp)
target_link_libraries(biodyn PRIVATE biodyn_cli biodyn::analysis)
