# The one-way arrows between the folders (docs/design.md, layers), checked on the sources.
add_test(NAME architecture.layering
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake)
set_tests_properties(architecture.layering PROPERTIES LABELS "unit")

# The project speaks of itself alone (the rules are in toolchain/check-hygiene.sh), checked on
# every file under git; skipped outside a git work tree.
add_test(NAME architecture.hygiene
         COMMAND bash ${PROJECT_SOURCE_DIR}/toolchain/check-hygiene.sh ${PROJECT_SOURCE_DIR})
# The check itself: a fixture with each forbidden phrase is caught, the allowed lines pass.
add_test(NAME architecture.hygiene_check
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hygiene_test.sh
                 ${PROJECT_SOURCE_DIR}/toolchain/check-hygiene.sh)
set_tests_properties(architecture.hygiene architecture.hygiene_check PROPERTIES
                     LABELS "unit" SKIP_RETURN_CODE 77)
