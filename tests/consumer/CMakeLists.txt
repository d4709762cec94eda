# A project outside biodyn with a model file of its own, built against biodyn
# either installed (find_package, tests/consumer/check_consumer.sh install)
# or as a subproject (-DBIODYN_SOURCE_DIR=..., check_consumer.sh subdirectory).
cmake_minimum_required(VERSION 3.22)
project(biodyn_consumer LANGUAGES CXX)

if(BIODYN_SOURCE_DIR)
  add_subdirectory(${BIODYN_SOURCE_DIR} biodyn)
else()
  set(BIODYN_REQUIRED_VERSION 0.1 CACHE STRING "the biodyn version asked for (tests/consumer/check_consumer.sh)")
  find_package(biodyn ${BIODYN_REQUIRED_VERSION} REQUIRED)
endif()

biodyn_add_model(spring_mass ${CMAKE_CURRENT_SOURCE_DIR}/spring_mass.yaml)
biodyn_model_registry(consumer_models)

add_executable(consumer main.cpp)
# spring_mass.hpp comes with its model target, the kernels with the registry.
target_link_libraries(consumer PRIVATE consumer_models biodyn_model_spring_mass biodyn::optimize)
