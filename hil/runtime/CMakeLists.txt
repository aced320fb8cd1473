# hil/runtime/: what runs on the control PC. No simulator, no simulated boards, no fault
# injection (tests/architecture checks the includes).
icub_install_headers()

# The real-time runner's primitives, independent of the controller: the activate-time thread
# set-up, the absolute-time schedule and its overrun policy, the telemetry ring and logger thread
# (CSV and candump logs), the stop signals.
icub_add_library(icub_hil_runtime SOURCES realtime.cpp periodic_schedule.cpp telemetry_logger.cpp
                 stop_signal.cpp DEPS Threads::Threads icub_can_transport)

# The host half over CAN: RobotInterface + Controller and their lifecycle (start-up, crane
# start-up, run, shut-down).
icub_add_library(icub_hil_controller_node SOURCES controller_node.cpp
                 DEPS icub_control icub_firmware_if)

# The real-time runner: a ControllerNode on real transports, on the absolute-time schedule, with
# the telemetry logger thread and the stop signals.
icub_add_library(icub_hil_realtime_runner SOURCES realtime_runner.cpp
                 DEPS icub_hil_controller_node icub_hil_runtime)

# The control PC's pre-flight checks (CAN interfaces from sysfs and rtnetlink, the RT kernel and
# the controller core) and least privilege (user, capabilities, limits).
icub_add_library(icub_hil_preflight SOURCES preflight.cpp privileges.cpp
                 DEPS icub_firmware_if icub_can_netlink)

# How the reports write JSON (json_report.hpp): nlohmann::json, header-only.
find_package(nlohmann_json 3 REQUIRED)
icub_add_library(icub_json_report INTERFACE DEPS nlohmann_json::nlohmann_json)

# The link to a supervisor on the same host (an operator's panel, the SIL plant): its time grid
# and requests in, the controller's status out, through POSIX shared memory.
icub_add_library(icub_hil_supervisor SOURCES supervisor_link.cpp DEPS icub_hil_realtime_runner)

# The data directory of the programs (plot tools, scenarios, topologies) at run time: installed
# next to the program, or the source tree of the build tree it runs from (data_dir.hpp).
icub_add_library(icub_hil_data_dir SOURCES data_dir.cpp)
target_compile_definitions(icub_hil_data_dir PRIVATE
  ICUB_DATADIR_FROM_BINDIR="${ICUB_DATADIR_FROM_BINDIR}")
# The robot configuration file (controller, start-up, runner) read and written through the
# structs' field lists; its checks construct the controller, hence the model.
icub_add_library(icub_hil_robot_config SOURCES robot_config.cpp
                 DEPS icub_hil_realtime_runner icub_control icub_model icub_config_yaml)

# The robot configuration file's defaults, installed with the data (the control PC's install copies
# it to /etc/icub/robot.yaml).
install(FILES robot.yaml DESTINATION "${ICUB_INSTALL_DATADIR}/hil/runtime" COMPONENT runtime)
