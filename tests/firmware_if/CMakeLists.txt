# firmware_if/ tests. Labels: unit (also under ASan/UBSan), fuzz (the decoder under libFuzzer).

# The protocol codec: golden byte vectors for every message, round trips, rejections, no heap.
icub_add_test(protocol_test SOURCES protocol_test.cpp DEPS icub_can_protocol icub_model LABELS unit)

# The decoder under libFuzzer (clang, ASan, UBSan) for a bounded time; skipped without clang.
find_program(ICUB_CLANGXX NAMES clang++-14 clang++)
if(ICUB_CLANGXX)
  set(ICUB_FUZZ_SECONDS 10 CACHE STRING "Seconds the protocol fuzz test runs the fuzzer")
  add_test(NAME firmware_if.protocol_fuzz
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/protocol_fuzz_test.sh ${ICUB_CLANGXX}
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/protocol_fuzz
                   ${ICUB_FUZZ_SECONDS})
  set_tests_properties(firmware_if.protocol_fuzz PROPERTIES LABELS "fuzz" SKIP_RETURN_CODE 77
                       TIMEOUT 300)
endif()

# The topology file's validation (the shipped files load) and the bus budget (hand arithmetic on
# the default topology).
icub_add_test(topology_test SOURCES topology_test.cpp DEPS icub_firmware_if LABELS unit)
target_compile_definitions(topology_test PRIVATE ICUB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
icub_add_test(bus_load_test SOURCES bus_load_test.cpp DEPS icub_firmware_if LABELS unit)

# The user-space virtual bus (wire time, arbitration, queues, bus-off, no heap; busy time over a
# second of each default bus's traffic equals the bus-load budget within 1%) and candump logs
# (format; a recorded run read back by can-utils' log2asc).
icub_add_test(virtual_bus_test SOURCES virtual_bus_test.cpp
              DEPS icub_can_transport icub_can_protocol icub_firmware_if LABELS unit)
icub_add_test(candump_log_test SOURCES candump_log_test.cpp
              DEPS icub_can_transport icub_can_protocol LABELS unit)

# The robot interface against the simulator's virtual boards over the default topology's virtual
# buses: start-up, full cycles (frame order, wire times, values), watchdog, missing and
# incompatible boards, a silent board and a fault word at run time, shut-down, no heap.
icub_add_test(robot_interface_test SOURCES robot_interface_test.cpp
              DEPS icub_firmware_if icub_can_transport icub_sil_boards icub_sil_fault_transport LABELS unit)

# SocketCAN: the configure-time errors on a kernel without CAN; the vcan tests of the same
# file run in the QEMU guest (tests/vcan, label vcan).
icub_add_test(socketcan_test SOURCES socketcan_test.cpp DEPS icub_can_transport icub_can_protocol
              LABELS unit)

# The virtual bus across processes (POSIX shared memory, lock-free rings): a forked remote.
icub_add_test(shared_bus_test SOURCES shared_bus_test.cpp DEPS icub_can_transport icub_can_protocol
              LABELS unit)

# The strict file and document rules every configuration reader shares (firmware_if/yaml_reader.hpp).
icub_add_test(yaml_reader_test SOURCES yaml_reader_test.cpp DEPS icub_config_yaml LABELS unit)
