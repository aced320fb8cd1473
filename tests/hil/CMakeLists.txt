# hil/ tests. Label sim: seconds of simulated time, release only.

# The host half's lifecycle over CAN in SIL mode 1: start-up on the crane, the stops (a short SIL
# run: unit, so it runs under ASan/UBSan too).
icub_add_test(controller_node_test SOURCES controller_node_test.cpp DEPS icub_hil_can_loop
              LABELS unit)

# The real-time runner on buses where no board answers: the failed start-up's report, one state
# row per period, every frame logged; a stop before the start sends no torque.
icub_add_test(realtime_runner_test SOURCES realtime_runner_test.cpp DEPS icub_hil_realtime_runner
              LABELS unit)

# SIL mode 1: the paper's experiment over CAN, bit-identical logs, the logical latency, no heap.
icub_add_test(can_loop_test SOURCES can_loop_test.cpp DEPS icub_hil_push_experiment LABELS sim)
if(TARGET can_loop_test)
  target_compile_definitions(can_loop_test PRIVATE
    ICUB_HIL_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/hil/scenarios")
endif()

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


# The fault scenario files (hil/faults/*.yaml, docs/FAULTS.md): every shipped file loads and
# covers the fault list; bad files name file, line, field and expectation.
icub_add_test(fault_scenario_test SOURCES fault_scenario_test.cpp DEPS icub_hil_fault_scenario
              LABELS unit)
if(TARGET fault_scenario_test)
  target_compile_definitions(fault_scenario_test PRIVATE
    ICUB_HIL_FAULTS_DIR="${PROJECT_SOURCE_DIR}/hil/faults")
endif()

# `icub-sil balance` through its library function: summary, CSV, determinism, option errors, the
# plot (skipped without python3 + matplotlib).
icub_add_test(balance_command_test SOURCES balance_command_test.cpp
              DEPS icub_hil_balance_command LABELS sim)

# The paper's push experiment ([M4]): FLIP, LIP, mismatch, stepping disabled, the 2x ratio,
# allocations, file errors; the experiment file is read from the source tree.
icub_add_test(push_experiment_test SOURCES push_experiment_test.cpp
              DEPS icub_hil_push_experiment LABELS sim)
if(TARGET push_experiment_test)
  target_compile_definitions(push_experiment_test PRIVATE
    ICUB_HIL_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/hil/scenarios")
endif()

# The controller's reactions to a step that goes wrong ([M4]): early, late and missing touchdown
# (the right F/T reading tampered with), an unreachable target; from one set-up snapshot.
icub_add_test(step_reactions_test SOURCES step_reactions_test.cpp
              DEPS icub_hil_push_experiment LABELS sim)
if(TARGET step_reactions_test)
  target_compile_definitions(step_reactions_test PRIVATE
    ICUB_HIL_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/hil/scenarios")
endif()

# The fault matrix: every shipped scenario on the paper's push over CAN, judged row by row
# (detection bound, reaction, torques, recovery); the matrix's table and JSON.
if(TARGET icub_hil_fault_matrix)
  icub_add_test(fault_matrix_test SOURCES fault_matrix_test.cpp DEPS icub_hil_fault_matrix
                LABELS sim)
endif()

# `icub-sil robot` up to its first frame: root refused, pre-flight errors, file errors, no CAN.
if(TARGET icub_hil_robot_command)
  icub_add_test(robot_command_test SOURCES robot_command_test.cpp DEPS icub_hil_robot_command
                LABELS unit)
endif()

# The timing budget ([M6]): the logical latency of the lockstep against the bus model, the
# measured latency's arithmetic, the timing command's table and JSON, its exit status 2.
if(TARGET icub_hil_timing)
  icub_add_test(timing_budget_test SOURCES timing_budget_test.cpp DEPS icub_hil_timing LABELS sim)
endif()

# The instruction count of a host cycle (read + update + write) in the step's swing, over CAN
# in lockstep, under callgrind (stable on a loaded machine, unlike the clock): tick_instructions
# sets up the paper's experiment with instrumentation off and counts 200 swing ticks inside
# ControllerNode::cycle only (tick_instructions.cpp). Release only, and only with valgrind.
# The budget: measured 236059 instructions per host cycle (GCC 12.2, Release, valgrind 3.19, the
# same count run after run; a whole CanLoop::step with the simulator is 550k) + ~15%. Raise it
# only with a reason in the commit (a new stage of the tick); lower it when a change saves.
set(ICUB_TICK_INSTRUCTIONS_BUDGET 272000)
set(ICUB_TICK_INSTRUCTIONS_TICKS 200)
find_program(ICUB_VALGRIND valgrind)
if(TARGET icub_hil_push_experiment AND ICUB_BUILD_SIM_TESTS)
  add_executable(tick_instructions tick_instructions.cpp)
  target_link_libraries(tick_instructions PRIVATE icub_hil_push_experiment icub_flags)
  if(ICUB_VALGRIND AND CMAKE_BUILD_TYPE STREQUAL "Release")
    add_test(NAME hil.tick_instructions
             COMMAND ${CMAKE_COMMAND} -DVALGRIND=${ICUB_VALGRIND}
                     -DEXE=$<TARGET_FILE:tick_instructions>
                     -DTICKS=${ICUB_TICK_INSTRUCTIONS_TICKS}
                     -DBUDGET=${ICUB_TICK_INSTRUCTIONS_BUDGET}
                     -DOUT=${CMAKE_CURRENT_BINARY_DIR}/tick_instructions.callgrind.out
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/tick_instructions.cmake)
    set_tests_properties(hil.tick_instructions PROPERTIES LABELS sim TIMEOUT 120)
  endif()
endif()

# `icub-sil bus-load` through its library function: the default topology passes (exit 0), a
# topology above the limit is refused (1), a bad file names itself (2), the JSON report.
if(TARGET icub_hil_bus_load_command)
  icub_add_test(bus_load_command_test SOURCES bus_load_command_test.cpp
                DEPS icub_hil_bus_load_command LABELS unit)
endif()

# Deployment ([M6]): the pre-flight checks on a fake sysfs tree (and the rtnetlink query's failure
# path on this kernel), least privilege with injected credentials, the preflight and interfaces
# commands, the systemd units and scripts (systemd-analyze verify when present, bash -n, can-up.sh
# --dry-run).
if(TARGET icub_hil_preflight_command)
  icub_add_test(preflight_test SOURCES preflight_test.cpp DEPS icub_hil_preflight LABELS unit)
  icub_add_test(privileges_test SOURCES privileges_test.cpp DEPS icub_hil_preflight LABELS unit)
  icub_add_test(preflight_command_test SOURCES preflight_command_test.cpp
                DEPS icub_hil_preflight_command LABELS unit)
  icub_add_test(systemd_units_test SOURCES systemd_units_test.cpp LABELS unit)
  target_compile_definitions(systemd_units_test PRIVATE ICUB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# SIL mode 2 (hil/sil.hpp): the paper's experiment with the plant and the controller in two
# processes over the cross-process virtual buses, paced in real time (~10 s of wall time; the one
# such run); `icub-sil sil` exits 0 only if the plant judged the robot recovered. Label paced:
# its outcome depends on wall-clock scheduling (on this shared 2-core machine 2 of 7 runs fell
# after wake-ups 2-7 ms late), so the release suite leaves it out; `ctest --preset paced` runs
# it, on a quiet machine or a control PC.
if(TARGET icub-sil)
  add_test(NAME SilPaced.ThePaperExperimentRecovers
           COMMAND $<TARGET_FILE:icub-sil> sil --mode paced
                   ${PROJECT_SOURCE_DIR}/hil/scenarios/paper_push_recovery.yaml --quiet)
  # RUN_SERIAL: real time on two shared cores; the other tests would starve it.
  set_tests_properties(SilPaced.ThePaperExperimentRecovers PROPERTIES LABELS paced TIMEOUT 120
                       RUN_SERIAL TRUE)
endif()

# The plant's hanging start (the crane start-up) over the default topology's virtual buses with a
# hand-written host: homing by POSITION_MOVE, lowering onto the feet; the standing start kept.
icub_add_test(plant_node_test SOURCES plant_node_test.cpp DEPS icub_hil_can_loop LABELS sim)

# The crane start-up over CAN (SIL mode 1): hanging, homing in position mode, F/T calibration,
# lowering, torque mode from gravity compensation, gain ramp; the refusals. Seconds simulated.
icub_add_test(crane_startup_test SOURCES crane_startup_test.cpp DEPS icub_hil_push_experiment
              LABELS sim)
if(TARGET crane_startup_test)
  target_compile_definitions(crane_startup_test PRIVATE
    ICUB_HIL_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/hil/scenarios")
endif()
