# tests/hil/runtime: the tests of hil/runtime/. Label sim: seconds of simulated time, release only.

# The host half's lifecycle over CAN in SIL mode 1: start-up on the crane, the stops (a short SIL
# run: unit, so it runs under ASan/UBSan too).
icub_add_test(controller_node_test SOURCES controller_node_test.cpp DEPS icub_hil_can_loop
              LABELS unit)

# The real-time runner on buses where no board answers: the failed start-up's report, one state
# row per period, every frame logged; a stop before the start sends no torque.
icub_add_test(realtime_runner_test SOURCES realtime_runner_test.cpp DEPS icub_hil_realtime_runner
              LABELS unit)

# The runner's primitives (icub_hil_runtime), unit tests also built and run under ASan/UBSan:
# the real-time set-up's report against the thread's actual state and its forced failures; the
# overrun policy on made-up times and the real schedule loosely; the SPSC ring under two threads
# (order, no loss, drops, no heap); the logger's files byte for byte; the stop signals in a child.
icub_add_test(realtime_test SOURCES realtime_test.cpp DEPS icub_hil_runtime LABELS unit)
icub_add_test(periodic_schedule_test SOURCES periodic_schedule_test.cpp DEPS icub_hil_runtime
              LABELS unit)
icub_add_test(telemetry_ring_test SOURCES telemetry_ring_test.cpp DEPS icub_hil_runtime
              LABELS unit)
icub_add_test(telemetry_logger_test SOURCES telemetry_logger_test.cpp DEPS icub_hil_runtime
              LABELS unit)
icub_add_test(stop_signal_test SOURCES stop_signal_test.cpp DEPS icub_hil_runtime LABELS unit)

# The pre-flight checks on a fake sysfs tree (and the rtnetlink query's failure path on a kernel
# without CAN), least privilege with injected credentials.
if(TARGET icub_hil_preflight)
  icub_add_test(preflight_test SOURCES preflight_test.cpp DEPS icub_hil_preflight LABELS unit)
  icub_add_test(privileges_test SOURCES privileges_test.cpp DEPS icub_hil_preflight LABELS unit)
endif()

# The crane start-up over CAN (SIL mode 1): hanging, homing in position mode, F/T calibration,
# lowering, torque mode from gravity compensation, gain ramp; the refusals. Seconds simulated.
icub_add_test(crane_startup_test SOURCES crane_startup_test.cpp DEPS icub_hil_push_experiment
              LABELS sim)
if(TARGET crane_startup_test)
  target_compile_definitions(crane_startup_test PRIVATE
    ICUB_HIL_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/hil/experiments/scenarios")
endif()

# The reports' JSON writer: control characters, NaN and infinities, invalid UTF-8, key order.
icub_add_test(json_report_test SOURCES json_report_test.cpp DEPS icub_json_report LABELS unit)

# The supervisor link: grid, requests and status across two processes; refusals.
icub_add_test(supervisor_link_test SOURCES supervisor_link_test.cpp DEPS icub_hil_supervisor
              LABELS unit)

# The data directory: ICUB_DATA_DIR first (a bad one named), else the build tree's source tree
# (the installed case is tests/install's).
icub_add_test(data_dir_test SOURCES data_dir_test.cpp DEPS icub_hil_data_dir LABELS unit)
target_compile_definitions(data_dir_test PRIVATE ICUB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The robot configuration file: round trips field by field, the shipped robot.yaml, every field
# settable (the controller's through a constructed Controller), bad files naming file, line and
# field.
icub_add_test(robot_config_test SOURCES robot_config_test.cpp DEPS icub_hil_robot_config
              LABELS unit)
if(TARGET robot_config_test)
  target_compile_definitions(robot_config_test PRIVATE ICUB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# The command-line checks: finite numbers in their ranges, seeds as digits, distinct output files.
find_package(CLI11 CONFIG REQUIRED)
icub_add_test(cli_checks_test SOURCES cli_checks_test.cpp DEPS CLI11::CLI11 icub_control LABELS unit)
