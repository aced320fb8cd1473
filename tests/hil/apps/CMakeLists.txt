# tests/hil/apps: the tests of hil/apps/. Label sim: seconds of simulated time, release only.

# `icub-controller run` up to its first frame: root refused, pre-flight errors, file errors, no CAN.
if(TARGET icub_hil_robot_command)
  icub_add_test(robot_command_test SOURCES robot_command_test.cpp DEPS icub_hil_robot_command
                LABELS unit)
endif()

# `icub-controller bus-load` through its library function: the default topology passes (exit 0), a
# topology above the limit is refused (1), a bad file names itself (2), the JSON report.
if(TARGET icub_hil_bus_load_command)
  icub_add_test(bus_load_command_test SOURCES bus_load_command_test.cpp
                DEPS icub_hil_bus_load_command LABELS unit)
endif()

# The preflight and interfaces commands, the systemd units and scripts (systemd-analyze verify
# when present, bash -n, can-up.sh --dry-run).
if(TARGET icub_hil_preflight_command)
  icub_add_test(preflight_command_test SOURCES preflight_command_test.cpp
                DEPS icub_hil_preflight_command LABELS unit)
  icub_add_test(systemd_units_test SOURCES systemd_units_test.cpp LABELS unit)
  # The units as the control PC's install writes them (prefix /usr/local).
  block()
    set(PREFIX /usr/local)
    set(BINDIR bin)
    set(HELPERDIR libexec/icub_push_recovery)
    set(DOCDIR share/doc/icub_push_recovery)
    set(OUT "${CMAKE_CURRENT_BINARY_DIR}/units")
    include("${PROJECT_SOURCE_DIR}/toolchain/systemd/configure_units.cmake")
  endblock()
  target_compile_definitions(systemd_units_test PRIVATE ICUB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             ICUB_UNITS_DIR="${CMAKE_CURRENT_BINARY_DIR}/units")
  # Each unit's `systemd-analyze security --offline` exposure at most 2.0 (skipped without it).
  add_test(NAME apps.unit_exposure
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/unit_exposure_test.sh
                   ${CMAKE_CURRENT_BINARY_DIR}/units 2.0)
  set_tests_properties(apps.unit_exposure PROPERTIES LABELS unit SKIP_RETURN_CODE 77)
  # The units' system-call allow-lists under the programs they run: the controller's activation in
  # the shared-memory SIL (2 s simulated, ~3 s wall), the CAN list and bring-up steps; any refused
  # call fails it. syscall_filter_exec (libseccomp) is a test tool, never installed. Release only.
  find_path(ICUB_SECCOMP_INCLUDE_DIR seccomp.h)
  find_library(ICUB_SECCOMP_LIBRARY seccomp)
  if(ICUB_SECCOMP_INCLUDE_DIR AND ICUB_SECCOMP_LIBRARY AND ICUB_BUILD_SIM_TESTS
     AND TARGET icub-sil AND TARGET icub-controller)
    add_executable(syscall_filter_exec syscall_filter_exec.cpp)
    target_include_directories(syscall_filter_exec PRIVATE ${ICUB_SECCOMP_INCLUDE_DIR})
    target_link_libraries(syscall_filter_exec PRIVATE ${ICUB_SECCOMP_LIBRARY} icub_flags)
    add_test(NAME apps.unit_syscall_filter
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/unit_syscall_filter_test.sh
                     ${CMAKE_CURRENT_BINARY_DIR}/units $<TARGET_FILE:syscall_filter_exec>
                     $<TARGET_FILE:icub-sil> $<TARGET_FILE:icub-controller>
                     ${PROJECT_SOURCE_DIR}/toolchain/can-up.sh)
    set_tests_properties(apps.unit_syscall_filter PROPERTIES LABELS sim SKIP_RETURN_CODE 77
                         TIMEOUT 60)
  endif()
endif()

# can-up.sh refuses every interface name Linux's rules refuse before any ip command (--dry-run,
# a stand-in icub-controller and a fake sysfs: no root, no interface touched).
add_test(NAME apps.can_up_interface_names
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/can_up_names_test.sh
                 ${PROJECT_SOURCE_DIR}/toolchain/can-up.sh)
set_tests_properties(apps.can_up_interface_names PROPERTIES LABELS "unit")

# icub-controller links no simulator, simulated boards, fault injection or experiments (its
# symbols), and its help offers no simulation option.
find_program(ICUB_NM nm)
if(TARGET icub-controller AND ICUB_NM)
  add_test(NAME apps.controller_program_has_no_simulation
           COMMAND ${CMAKE_COMMAND} -DNM=${ICUB_NM} -DEXE=$<TARGET_FILE:icub-controller>
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/controller_program.cmake)
  set_tests_properties(apps.controller_program_has_no_simulation PROPERTIES LABELS unit)
endif()

# No input accepted with a wrong meaning (tests/tools/malformed_inputs.py): a corpus generated from
# the shipped files and every subcommand's options (each field set to nan, inf, -1, 0, 1e300,
# 1e-300, a word, a list, its range's ends; the file empty, cut short, a directory, a FIFO, a
# device, over 1 MiB, with a NUL, an alias, a second document, a key twice; options to nan, inf,
# words, seeds past 64 bits; two outputs on one file, an output on an input). Each case expects
# an error naming the file and the field (or the option), or the value given read back from a
# configuration dump (print-config, interfaces, bus-load --json, faults --list, --print-config);
# a crash, a hang (2 s a case) or an input accepted with a wrong meaning fails it. Skipped without
# PyYAML.
find_package(Python3 COMPONENTS Interpreter)
if(TARGET icub-sil AND TARGET icub-controller AND Python3_Interpreter_FOUND)
  add_test(NAME apps.malformed_inputs
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/tools/malformed_inputs.py
                   --sil $<TARGET_FILE:icub-sil> --controller $<TARGET_FILE:icub-controller>
                   --source ${PROJECT_SOURCE_DIR} --workers 2 --timeout 2)
  set_tests_properties(apps.malformed_inputs PROPERTIES LABELS unit SKIP_RETURN_CODE 77
                       PROCESSORS 2 TIMEOUT 300)
endif()
