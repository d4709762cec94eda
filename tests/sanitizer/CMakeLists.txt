# The sanitizer build's own test (BIODYN_SANITIZE): planted defects must stop
# their program with the sanitizer's report. If these fail, a passing
# sanitizer suite proves nothing.
add_executable(sanitizer_planted planted.cpp)
add_test(NAME sanitizer_halts_on_undefined_behaviour
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_planted.sh $<TARGET_FILE:sanitizer_planted> ub
                 "runtime error: signed integer overflow")
add_test(NAME sanitizer_halts_on_heap_overflow
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_planted.sh $<TARGET_FILE:sanitizer_planted> heap
                 "heap-buffer-overflow")
