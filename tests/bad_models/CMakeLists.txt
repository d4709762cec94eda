# Bad model files: every one must give a single located diagnostic from
# biodyn-gen and write nothing (see expected.txt and check_bad_models.sh).
if(TARGET biodyn-gen)
  add_test(NAME generator_bad_models
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_bad_models.sh $<TARGET_FILE:biodyn-gen>)
endif()
