# The one-way arrows of DESIGN.md section 2, checked on the sources.
add_test(NAME architecture.layering
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake)
set_tests_properties(architecture.layering PROPERTIES LABELS "unit")
