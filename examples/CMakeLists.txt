# One small program per study; each writes CSV, JSON and PNG under results/.
find_package(nlohmann_json 3 REQUIRED)

add_executable(rowing_sweep rowing_sweep.cpp)
target_link_libraries(rowing_sweep PRIVATE biodyn::models)

# The studies: examples/studies/<name>.cpp registers the study <name>. They
# form an object library (so every registration is linked) used by the
# `biodyn study` command and by one program study_<name> each.
file(GLOB study_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/studies/*.cpp)
list(REMOVE_ITEM study_sources ${CMAKE_CURRENT_SOURCE_DIR}/studies/study.cpp
                               ${CMAKE_CURRENT_SOURCE_DIR}/studies/study_main.cpp)
add_library(biodyn_studies OBJECT studies/study.cpp studies/common/cycling.cpp studies/common/rowing.cpp
            ${study_sources})
target_include_directories(biodyn_studies PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/studies)
target_link_libraries(biodyn_studies PUBLIC biodyn::models nlohmann_json::nlohmann_json)
find_package(NLopt QUIET)
if(NLopt_FOUND)
  target_link_libraries(biodyn_studies PUBLIC NLopt::nlopt)
  target_compile_definitions(biodyn_studies PUBLIC BIODYN_HAVE_NLOPT=1)
endif()
add_library(biodyn::studies ALIAS biodyn_studies)

foreach(source IN LISTS study_sources)
  get_filename_component(name ${source} NAME_WE)
  add_executable(study_${name} studies/study_main.cpp)
  target_compile_definitions(study_${name} PRIVATE BIODYN_STUDY="${name}")
  target_link_libraries(study_${name} PRIVATE biodyn::studies)
endforeach()
