# firmware_if/: the CAN protocol codec (pure encode/decode, no dependencies: icub_can_protocol),
# the transports (icub_can_transport: SocketCAN, the user-space virtual bus in one process and
# across processes, candump logs), the configuration files' YAML reader (icub_config_yaml), the
# topology and its bus budget (configure time), and the robot interface (read/write, start-up,
# shut-down).
icub_add_library(icub_can_protocol SOURCES protocol.cpp)

# Transports behind firmware_if/transport.hpp: SocketCAN, the user-space virtual bus (lockstep
# and across processes), candump logs.
icub_add_library(icub_can_transport SOURCES virtual_bus.cpp shm_segment.cpp shared_bus.cpp
                 candump_log.cpp socketcan.cpp)

# The configuration files' YAML reader (file, line and field in every error): no CAN, no robot
# interface, so that sim/ and the experiments read YAML without them.
find_package(yaml-cpp REQUIRED)
icub_add_library(icub_config_yaml SOURCES yaml_reader.cpp DEPS icub_model yaml-cpp)

# The default topology is compiled in from its YAML file, so the executables need no source tree.
set(ICUB_DEFAULT_TOPOLOGY_REL "firmware_if/topologies/icub_1khz.yaml")
set(_topology "${PROJECT_SOURCE_DIR}/${ICUB_DEFAULT_TOPOLOGY_REL}")
file(READ "${_topology}" ICUB_DEFAULT_TOPOLOGY_YAML)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_topology}")
configure_file(default_topology.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_topology.cpp @ONLY)

icub_add_library(icub_firmware_if
  SOURCES topology.cpp bus_load.cpp robot_interface.cpp ${CMAKE_CURRENT_BINARY_DIR}/default_topology.cpp
  DEPS icub_can_protocol icub_model icub_config_yaml)

# A CAN interface's bit timing and state over rtnetlink, for the pre-flight checks
# (hil/runtime/preflight.hpp). No dependencies; the second file that may include a CAN kernel header.
icub_add_library(icub_can_netlink SOURCES can_netlink.cpp)

icub_install_headers(EXCLUDE topologies)
icub_install_data(firmware_if/topologies PATTERN "*.yaml")
