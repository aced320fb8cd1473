# The vcan guest (DESIGN.md section 6): Debian's stock kernel with the vcan module under QEMU,
# booted once, running static builds of the tests that need kernel CAN; the suite fails unless
# the guest reports success. Label vcan. Not under the sanitizers (static linking) nor when
# cross-compiling.
if(ICUB_SANITIZE OR CMAKE_CROSSCOMPILING)
  return()
endif()
find_program(ICUB_QEMU qemu-system-x86_64)
if(NOT ICUB_QEMU)
  message(WARNING "tests/vcan: qemu-system-x86_64 not found (toolchain/install-deps.sh): no vcan test")
  return()
endif()

add_executable(socketcan_static ${PROJECT_SOURCE_DIR}/tests/firmware_if/socketcan_test.cpp)
target_link_libraries(socketcan_static PRIVATE icub_can_transport icub_can_protocol GTest::gtest_main
                      icub_flags)
target_link_options(socketcan_static PRIVATE -static)

add_test(NAME vcan.guest
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_guest.sh ${CMAKE_CURRENT_BINARY_DIR}/guest
                 $<TARGET_FILE:socketcan_static>)
set_tests_properties(vcan.guest PROPERTIES LABELS "vcan" TIMEOUT 900)
