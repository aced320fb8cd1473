# hil/: executables and the real-time runner. icub-sil runs the paper's push-recovery experiment
# over CAN in lockstep by default (`icub-sil push-recovery`, SIL mode 1); `push-sweep`,
# `balance`, `sim`, `model-summary` and `bus-load` are its other subcommands. The commands are libraries so that tests run their code paths. With
# ICUB_BUILD_APPS off (the asan-ubsan preset, whose unit tests need only the in-process loop and
# the sim command) the executable and the other command libraries are not built.
find_package(CLI11 CONFIG REQUIRED)
find_package(Python3 COMPONENTS Interpreter)

# The in-process closed loop (header only: the controller's tests and benchmarks use it too).
icub_add_library(icub_hil_inprocess INTERFACE DEPS icub_control icub_sim icub_sim_scenario)

icub_add_library(icub_hil_sim_command SOURCES sim_command.cpp DEPS icub_sim icub_sim_scenario)

# The host half over CAN (ControllerNode: RobotInterface + Controller and their lifecycle) and
# SIL mode 1 (CanLoop: it, the simulator and the virtual boards on in-process virtual buses).
icub_add_library(icub_hil_can_loop SOURCES controller_node.cpp plant_node.cpp can_loop.cpp
                 DEPS icub_hil_inprocess icub_sim_boards icub_firmware_if icub_can_transport)

# The real-time runner's primitives, independent of the controller and the simulator: the
# activate-time thread set-up, the absolute-time schedule and its overrun policy, the telemetry
# ring and logger thread (CSV and candump logs), the stop signals. [M6]
find_package(Threads REQUIRED)
icub_add_library(icub_hil_runtime SOURCES realtime.cpp periodic_schedule.cpp telemetry_logger.cpp
                 stop_signal.cpp DEPS Threads::Threads icub_can_transport)

# The real-time runner: a ControllerNode on real transports, on the absolute-time schedule, with
# the telemetry logger thread and the stop signals (robot, paced and vcan SIL).
icub_add_library(icub_hil_realtime_runner SOURCES realtime_runner.cpp
                 DEPS icub_hil_can_loop icub_hil_runtime)


# Fault scenarios ([M6], docs/FAULTS.md): hil/faults/*.yaml, one file per fault of the matrix.
find_package(yaml-cpp REQUIRED)
icub_add_library(icub_hil_fault_scenario SOURCES fault_scenario.cpp DEPS icub_firmware_if yaml-cpp)
if(NOT ICUB_BUILD_APPS)
  return()
endif()

# Output files, temporary CSVs and the plot scripts (run with the interpreter found here; without
# one, --plot warns).
icub_add_library(icub_hil_run_files SOURCES run_files.cpp DEPS icub_control)
target_compile_definitions(icub_hil_run_files PRIVATE
  ICUB_HIL_SCRIPT_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
if(Python3_Interpreter_FOUND)
  target_compile_definitions(icub_hil_run_files PRIVATE ICUB_PYTHON3="${Python3_EXECUTABLE}")
else()
  message(WARNING "hil: no Python 3 interpreter: the commands' --plot will only warn")
endif()

icub_add_library(icub_hil_balance_command SOURCES balance_command.cpp
                 DEPS icub_hil_inprocess icub_hil_run_files)

icub_add_library(icub_hil_push_experiment SOURCES push_experiment.cpp push_runner.cpp
                 push_recovery_command.cpp push_sweep_command.cpp
                 DEPS icub_hil_inprocess icub_hil_can_loop icub_hil_run_files)

# SIL modes 2-4 (hil/sil.hpp): the plant and the controller processes over the cross-process
# virtual buses or SocketCAN, paced or in lockstep, and `icub-sil sil` that starts both.
icub_add_library(icub_hil_sil SOURCES sil_link.cpp sil_plant.cpp sil_controller.cpp
                 sil_command.cpp DEPS icub_hil_push_experiment icub_hil_realtime_runner)

icub_add_library(icub_hil_bus_load_command SOURCES bus_load_command.cpp DEPS icub_firmware_if)

# The fault matrix: the scenarios of hil/faults/ injected into the push experiment over CAN.
icub_add_library(icub_hil_fault_matrix SOURCES fault_injector.cpp fault_matrix.cpp
                 DEPS icub_hil_push_experiment icub_hil_fault_scenario icub_hil_run_files)

# The timing budget ([M6]): the push experiment over CAN (SIL mode 1) with a CLOCK_MONOTONIC
# phase clock on the node and the tick observer on the controller, per-tick timings, the
# sensor-to-setpoint latency with the modelled wire time, percentiles and deadline misses
# (hil/timing_budget.hpp); and the `timing` command (table and JSON).
icub_add_library(icub_hil_timing SOURCES timing_budget.cpp timing_command.cpp
                 DEPS icub_hil_push_experiment icub_hil_can_loop icub_hil_runtime)

# Deployment: the control PC's pre-flight checks (CAN interfaces from sysfs and rtnetlink, the
# RT kernel and the controller core) and least privilege (user, capabilities, limits); and the
# `preflight` and `interfaces` commands (docs/DEPLOYMENT.md).
icub_add_library(icub_hil_preflight SOURCES preflight.cpp privileges.cpp
                 DEPS icub_firmware_if icub_can_netlink)
icub_add_library(icub_hil_preflight_command SOURCES preflight_command.cpp DEPS icub_hil_preflight)

icub_add_library(icub_hil_robot_command SOURCES robot_command.cpp
                 DEPS icub_hil_preflight_command icub_hil_realtime_runner icub_can_transport
                      icub_hil_push_experiment)

# The executable's own sources as objects, so that the static build for the vcan guest
# (tests/vcan) links the same objects instead of compiling main.cpp (CLI11: 20 s) twice.
set(ICUB_SIL_LIBRARIES icub_model icub_control icub_sim icub_sim_scenario icub_hil_sim_command
    icub_hil_balance_command icub_hil_push_experiment icub_hil_bus_load_command
    icub_hil_preflight_command icub_hil_robot_command icub_hil_fault_matrix icub_hil_timing
    icub_hil_sil CLI11::CLI11)
add_library(icub_sil_main OBJECT main.cpp model_summary.cpp)
target_link_libraries(icub_sil_main PRIVATE ${ICUB_SIL_LIBRARIES} icub_flags)
add_executable(icub-sil $<TARGET_OBJECTS:icub_sil_main>)
target_link_libraries(icub-sil PRIVATE ${ICUB_SIL_LIBRARIES} icub_flags)
