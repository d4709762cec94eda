find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)  # sweep files
add_executable(biodyn main.cpp options.cpp inspect.cpp simulate.cpp study.cpp sweep.cpp)
target_link_libraries(biodyn PRIVATE biodyn::models biodyn::studies nlohmann_json::nlohmann_json yaml-cpp)
