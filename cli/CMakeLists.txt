find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)  # input schedules, problem and sweep files
add_executable(biodyn main.cpp options.cpp inspect.cpp schedule_file.cpp simulate.cpp study.cpp optimize.cpp sweep.cpp)
target_link_libraries(biodyn PRIVATE biodyn::models biodyn::studies biodyn::optimize nlohmann_json::nlohmann_json yaml-cpp)
