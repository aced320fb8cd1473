# The vcan guest (docs/design.md, SIL modes): Debian's stock kernel with the vcan module under QEMU,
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

# icub-sil, static, for SIL mode 4 in the guest (hil/sil/sil_modes.hpp: `icub-sil sil --mode lockstep`, the
# plant and the controller over vcan0-8 in lockstep); yaml-cpp from its static archive.
find_package(CLI11 CONFIG REQUIRED)  # imported targets are directory-scoped
add_executable(icub_sil_static $<TARGET_OBJECTS:icub_sil_main>)
get_target_property(ICUB_SIL_LIBRARIES icub-sil LINK_LIBRARIES)  # icub-sil's, statically
target_link_libraries(icub_sil_static PRIVATE ${ICUB_SIL_LIBRARIES})
target_link_options(icub_sil_static PRIVATE -static)
set_target_properties(icub_sil_static PROPERTIES
  RULE_LAUNCH_LINK ${CMAKE_CURRENT_SOURCE_DIR}/static_link.sh)

# icub-controller, static, the controller process of SIL mode 3 in the guest (beside icub-sil,
# which starts it).
add_executable(icub_controller_static $<TARGET_OBJECTS:icub_controller_main>)
get_target_property(ICUB_CONTROLLER_LIBRARIES icub-controller LINK_LIBRARIES)
target_link_libraries(icub_controller_static PRIVATE ${ICUB_CONTROLLER_LIBRARIES})
target_link_options(icub_controller_static PRIVATE -static)
set_target_properties(icub_controller_static PROPERTIES
  RULE_LAUNCH_LINK ${CMAKE_CURRENT_SOURCE_DIR}/static_link.sh)

# One boot: the SocketCAN tests, SIL mode 4 (lockstep; also the calibration of the guest's
# slowdown), then SIL mode 3 time-dilated (icub-controller and the plant paced over vcan0-8 with
# the wall clock stretched by twice the measured slowdown, at least 10x).
add_test(NAME vcan.guest
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_guest.sh ${CMAKE_CURRENT_BINARY_DIR}/guest
                 --sil $<TARGET_FILE:icub_sil_static> $<TARGET_FILE:icub_controller_static>
                 ${PROJECT_SOURCE_DIR}/hil/experiments/scenarios/paper_push_recovery.yaml
                 $<TARGET_FILE:socketcan_static>)
set_tests_properties(vcan.guest PROPERTIES LABELS "vcan" TIMEOUT 900)
