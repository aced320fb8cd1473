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

# No function over 100 lines in hil/, control/ and firmware_if/ (clang-tidy 14's
# readability-function-size on the build's compile_commands.json). Two clang-tidy runs at a time:
# ctest counts both. Not a unit test: it parses every source of those folders again (about two
# minutes on two cores).
add_test(NAME architecture.function_size
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/function_size.sh ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR} 2)
set_tests_properties(architecture.function_size PROPERTIES LABELS "architecture" PROCESSORS 2
                     TIMEOUT 900)
# The check itself on a fixture tree (a second or so): the boundary, headers once, the folders.
add_test(NAME architecture.function_size_check
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/function_size_test.sh
                 ${CMAKE_CURRENT_SOURCE_DIR}/function_size.sh)
set_tests_properties(architecture.function_size_check PROPERTIES LABELS "unit" SKIP_RETURN_CODE 77)
