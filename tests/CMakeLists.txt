# tests/: mirrors the source folders. Labels: unit (also run under ASan/UBSan), sim (longer
# simulator runs, release only), oracle (KDL, MuJoCo), regen (model regeneration), bench-smoke
# (benchmarks run once), install (the installed package), fuzz (the decoder and the readers under
# libFuzzer).
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(icub_test_support STATIC tools/alloc_counter.cpp tools/random_state.cpp)
target_include_directories(icub_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(icub_test_support PUBLIC icub_model GTest::gtest PRIVATE icub_flags)

# icub_add_test(name SOURCES ... [DEPS ...] [LABELS ...])
# Tests labelled sim only are not built when ICUB_BUILD_SIM_TESTS is OFF (the asan-ubsan preset,
# which runs the unit label only).
function(icub_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  if(NOT ICUB_BUILD_SIM_TESTS AND "${ARG_LABELS}" STREQUAL "sim")
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE icub_test_support GTest::gtest_main icub_flags ${ARG_DEPS})
  gtest_discover_tests(${name} PROPERTIES LABELS "${ARG_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(model)
add_subdirectory(sim)
add_subdirectory(control)
add_subdirectory(firmware_if)
add_subdirectory(hil)
add_subdirectory(vcan)
add_subdirectory(architecture)
add_subdirectory(fuzz)
add_subdirectory(install)
if(ICUB_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
