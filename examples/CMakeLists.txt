# One small program per study; each writes CSV and a PNG under results/.
add_executable(rowing_sweep rowing_sweep.cpp)
target_link_libraries(rowing_sweep PRIVATE biodyn::models)
