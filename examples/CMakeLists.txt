# Programs that use the libraries: the demo and one small program per study
# (each writes CSV, JSON and PNG under results/). Nothing here is needed by
# the CLI or the libraries.
add_executable(rowing_sweep rowing_sweep.cpp)
target_link_libraries(rowing_sweep PRIVATE biodyn::models)

foreach(source IN LISTS BIODYN_STUDY_SOURCES)
  get_filename_component(name ${source} NAME_WE)
  add_executable(study_${name} study_main.cpp)
  target_compile_definitions(study_${name} PRIVATE BIODYN_STUDY="${name}")
  target_link_libraries(study_${name} PRIVATE biodyn::analysis)
endforeach()
