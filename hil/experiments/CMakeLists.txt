# hil/experiments/: the simulated experiments, their reports and their commands.
icub_install_headers(EXCLUDE faults scenarios)
icub_install_data(hil/experiments/scenarios hil/experiments/faults PATTERN "*.yaml")

icub_add_library(icub_hil_sim_command SOURCES sim_command.cpp DEPS icub_sim icub_sim_scenario)
# The sweeps' worker pool (work_pool.hpp): results in index order, on every build.
icub_add_library(icub_hil_work_pool SOURCES work_pool.cpp DEPS Threads::Threads)
# The bounds J0, J1, J2 of a push (push_bounds.hpp): pure, on every build (its unit test runs
# under the sanitizers too).
icub_add_library(icub_hil_push_bounds SOURCES push_bounds.cpp DEPS icub_control icub_sim)
# How far a crossing step could reach with the legs clear of each other (crossing_reach.hpp):
# analysis on the model and the leg IK, on every build (its unit test runs under the sanitizers
# too).
icub_add_library(icub_hil_crossing_reach SOURCES segment_distance.cpp crossing_reach.cpp
                 DEPS icub_control)
if(NOT ICUB_BUILD_APPS)
  return()
endif()

# Output files, temporary CSVs and the plot tools (run with the interpreter found here; without
# one, --plot warns), found with the fault scenarios in the data directory.
icub_add_library(icub_hil_run_files SOURCES run_files.cpp DEPS icub_control icub_hil_data_dir)
if(Python3_Interpreter_FOUND)
  target_compile_definitions(icub_hil_run_files PRIVATE ICUB_PYTHON3="${Python3_EXECUTABLE}")
else()
  message(WARNING "hil: no Python 3 interpreter: the commands' --plot will only warn")
endif()

# "Recovered", the one definition every command judges a push by (recovery.hpp).
icub_add_library(icub_hil_recovery SOURCES recovery.cpp)

icub_add_library(icub_hil_balance_command SOURCES balance_command.cpp
                 DEPS icub_hil_inprocess icub_hil_run_files icub_hil_recovery)

# The sweep's cells run on a pool of threads (work_pool.hpp).
icub_add_library(icub_hil_push_experiment SOURCES push_experiment.cpp push_runner.cpp
                 push_recovery_command.cpp push_sweep_command.cpp
                 DEPS icub_hil_inprocess icub_hil_can_loop icub_hil_run_files icub_config_yaml
                      icub_hil_recovery icub_hil_work_pool icub_hil_push_bounds
                      icub_hil_crossing_reach)

# The fault matrix: the scenarios of faults/ injected into the push experiment over CAN, judged
# after the stop (standing, fell, or not capturable: capturability.hpp).
icub_add_library(icub_hil_fault_matrix SOURCES fault_matrix.cpp capturability.cpp
                 DEPS icub_hil_push_experiment icub_hil_fault_injector icub_hil_run_files
                      icub_json_report)

# The timing budget: the push experiment over CAN (SIL mode 1) with a CLOCK_MONOTONIC phase clock
# on the node and the tick observer on the controller, per-tick timings, the sensor-to-setpoint
# latency with the modelled wire time, percentiles and deadline misses (timing_budget.hpp); and
# the `timing` command (table and JSON).
icub_add_library(icub_hil_timing SOURCES timing_budget.cpp timing_command.cpp
                 DEPS icub_hil_push_experiment icub_hil_can_loop icub_hil_runtime icub_json_report)
