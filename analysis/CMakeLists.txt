# biodyn::analysis: the study framework and registry, continuation and
# shooting, the cycling and rowing helpers, and the studies themselves
# (analysis/studies/<name>.cpp registers the study <name>). The CLI's
# `biodyn study`, the one-study programs (study_<name>) and the tests link it.
# OBJECT: every study's registration is linked into each program.
find_package(nlohmann_json 3 REQUIRED)
file(GLOB study_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/studies/*.cpp)
add_library(biodyn_analysis OBJECT src/study.cpp src/cycling.cpp src/rowing.cpp src/revolution.cpp src/report.cpp src/parallel.cpp
            ${study_sources})
target_include_directories(biodyn_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Threads: the searches run their independent starts on every core (parallel.hpp).
find_package(Threads REQUIRED)
target_link_libraries(biodyn_analysis PUBLIC biodyn::models nlohmann_json::nlohmann_json Threads::Threads)
find_package(NLopt QUIET)
if(NLopt_FOUND)
  target_link_libraries(biodyn_analysis PUBLIC NLopt::nlopt)
  target_compile_definitions(biodyn_analysis PUBLIC BIODYN_HAVE_NLOPT=1)
endif()
add_library(biodyn::analysis ALIAS biodyn_analysis)
# The study sources, for the parent's one program per study.
set(BIODYN_STUDY_SOURCES ${study_sources} PARENT_SCOPE)
