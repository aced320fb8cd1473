# tests/hil/experiments: the tests of hil/experiments/. Label sim: seconds of simulated time, release only.

# `icub-sil balance` through its library function: summary, CSV, determinism, option errors, the
# plot (skipped without python3 + matplotlib).
icub_add_test(balance_command_test SOURCES balance_command_test.cpp
              DEPS icub_hil_balance_command LABELS sim)

# The sweeps' worker pool: results in index order whatever the order items end in, exceptions
# stop it and reach the caller, its threads joined.
icub_add_test(work_pool_test SOURCES work_pool_test.cpp DEPS icub_hil_work_pool LABELS unit)

# The paper's push experiment: FLIP, LIP, mismatch, stepping disabled, the 2x ratio,
# allocations, file errors; the experiment file is read from the source tree.
# Several steps in closed loop: a second step recovers what one cannot, each step recorded; a
# push beyond every plan of three steps stepped as a best effort and reported not capturable.
icub_add_test(multi_step_test SOURCES multi_step_test.cpp DEPS icub_hil_push_experiment LABELS sim)
icub_add_test(push_experiment_test SOURCES push_experiment_test.cpp
              DEPS icub_hil_push_experiment LABELS sim)
if(TARGET push_experiment_test)
  target_compile_definitions(push_experiment_test PRIVATE
    ICUB_HIL_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/hil/experiments/scenarios")
endif()

# The bounds J0, J1, J2 of a push (push_bounds.hpp) against hand values: one foot, two feet,
# forward, sideways, the adaptive step time.
icub_add_test(push_bounds_test SOURCES push_bounds_test.cpp DEPS icub_hil_push_bounds LABELS unit)

# The clearance check's distances (segments, boxes) against hand values and a dense sampling;
# a crossing step's reach (crossing_reach.hpp): both stances agree, the reported pose is the
# edge of 1 cm between the legs, the sweep's line.
icub_add_test(segment_distance_test SOURCES segment_distance_test.cpp
              DEPS icub_hil_crossing_reach LABELS unit)
icub_add_test(crossing_reach_test SOURCES crossing_reach_test.cpp
              DEPS icub_hil_crossing_reach LABELS unit)

# `icub-sil push-sweep` through its library function: a four-cell sweep serial and on two threads
# gives byte-identical CSVs and sane limits (about 5 s); option errors.
icub_add_test(push_sweep_test SOURCES push_sweep_test.cpp DEPS icub_hil_push_experiment
              LABELS sim)

# The full sweep: every stance, direction and step time (push_sweep_full_test.cpp, a few minutes
# on two cores). Label sweep, which the release test preset excludes: `ctest --preset sweep`.
if(TARGET icub_hil_push_experiment AND ICUB_BUILD_SIM_TESTS)
  add_executable(push_sweep_full_test push_sweep_full_test.cpp)
  target_link_libraries(push_sweep_full_test PRIVATE icub_test_support GTest::gtest_main icub_flags
                                                     icub_hil_push_experiment)
  target_compile_definitions(push_sweep_full_test PRIVATE
    ICUB_SWEEP_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  gtest_discover_tests(push_sweep_full_test PROPERTIES LABELS sweep TIMEOUT 3600
                       DISCOVERY_TIMEOUT 60)
endif()

# Several pushes in one experiment file: each timing, errors, the dump, closed-loop runs (a push
# in the swing and after the touchdown, an event that never comes, overlap, a push on a frame).
icub_add_test(push_list_test SOURCES push_list_test.cpp
              DEPS icub_hil_push_experiment LABELS sim)
if(TARGET push_list_test)
  target_compile_definitions(push_list_test PRIVATE
    ICUB_HIL_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/hil/experiments/scenarios")
endif()

# The controller's reactions to a step that goes wrong: early, late and missing touchdown
# (the right F/T reading tampered with), an unreachable target; from one set-up snapshot.
icub_add_test(step_reactions_test SOURCES step_reactions_test.cpp
              DEPS icub_hil_push_experiment LABELS sim)
if(TARGET step_reactions_test)
  target_compile_definitions(step_reactions_test PRIVATE
    ICUB_HIL_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/hil/experiments/scenarios")
endif()

# The fault matrix: every shipped scenario on the paper's push over CAN, judged row by row
# (detection bound, reaction, torques, recovery); the matrix's table and JSON.
if(TARGET icub_hil_fault_matrix)
  icub_add_test(fault_matrix_test SOURCES fault_matrix_test.cpp DEPS icub_hil_fault_matrix
                LABELS sim)
endif()

# The timing budget: the logical latency of the lockstep against the bus model, the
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

# The step time chosen per step, closed loop in the paper's set-up: lateral and forward pushes the
# nominal step falls at; no heap.
icub_add_test(adaptive_step_time_test SOURCES adaptive_step_time_test.cpp
              DEPS icub_hil_push_experiment LABELS sim)
if(TARGET adaptive_step_time_test)
  target_compile_definitions(adaptive_step_time_test PRIVATE
    ICUB_HIL_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/hil/experiments/scenarios")
endif()
