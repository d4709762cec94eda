find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)  # input schedules, problem and sweep files
# The commands without main(), so that the fuzz targets (tests/fuzz) can call
# the schedule and sweep readers. OBJECT: its objects go into each program.
add_library(biodyn_cli OBJECT options.cpp inspect.cpp schedule_file.cpp simulate.cpp study.cpp optimize.cpp sweep.cpp check.cpp)
target_include_directories(biodyn_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(biodyn_cli PUBLIC biodyn::models biodyn::analysis biodyn::optimize nlohmann_json::nlohmann_json yaml-cpp)
add_executable(biodyn main.cpp)
target_link_libraries(biodyn PRIVATE biodyn_cli biodyn::analysis)
