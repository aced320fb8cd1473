# tests/bench: Google Benchmark timings of model/ beside MuJoCo 2.2.2 and KDL 1.5 on the same
# reduced iCub model, in the same run (docs/design.md, targets). See tests/bench/README.md.
#   model_bench                the benchmark binary (Google Benchmark flags)
#   bench-table                builds and runs it (ICUB_BENCH_REPETITIONS repetitions) and prints
#                              the table, also written to <build>/tests/bench/model_bench_table.md
#   bench-callgrind            instructions per call under valgrind (stable on a loaded machine),
#                              written to <build>/tests/bench/model_bench_callgrind.md
#   ctest -L bench-smoke       runs every benchmark once, briefly: no timing thresholds
find_package(benchmark REQUIRED)
find_package(Python3 COMPONENTS Interpreter)

set(ICUB_BENCH_REPETITIONS 10 CACHE STRING "Repetitions per benchmark for the bench-table target")
set(ICUB_BENCH_MIN_TIME 0.1 CACHE STRING "Seconds per repetition for the bench-table target")

# The oracle columns need tests/model/oracle's icub_oracle_models (defined before this folder).
if(ICUB_ORACLES AND TARGET icub_oracle_models)
  set(_icub_bench_oracles ON)
else()
  set(_icub_bench_oracles OFF)
  if(ICUB_ORACLES)
    message(WARNING "tests/bench: ICUB_ORACLES is ON but there is no icub_oracle_models target; "
                    "model_bench is built without the MuJoCo and KDL columns")
  endif()
endif()

add_executable(model_bench model_bench.cpp model_bench_ours.cpp)
target_link_libraries(model_bench
  PRIVATE icub_test_support icub_model benchmark::benchmark icub_flags)
if(_icub_bench_oracles)
  target_sources(model_bench PRIVATE model_bench_mujoco.cpp model_bench_kdl.cpp)
  target_link_libraries(model_bench PRIVATE icub_oracle_models)
  target_compile_definitions(model_bench PRIVATE ICUB_BENCH_ORACLES=1)
else()
  target_compile_definitions(model_bench PRIVATE ICUB_BENCH_ORACLES=0)
endif()

set(_icub_bench_table ${CMAKE_CURRENT_SOURCE_DIR}/bench_table.py)
if(Python3_Interpreter_FOUND)
  add_custom_target(bench-table
    COMMAND ${Python3_EXECUTABLE} ${_icub_bench_table}
            --bench $<TARGET_FILE:model_bench>
            --repetitions ${ICUB_BENCH_REPETITIONS} --min-time ${ICUB_BENCH_MIN_TIME}
            --json ${CMAKE_CURRENT_BINARY_DIR}/model_bench.json
            --markdown ${CMAKE_CURRENT_BINARY_DIR}/model_bench_table.md
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    COMMENT "Running model_bench (${ICUB_BENCH_REPETITIONS} repetitions) and printing the table"
    USES_TERMINAL
    VERBATIM)
  add_dependencies(bench-table model_bench)

  find_program(ICUB_VALGRIND valgrind)
  if(ICUB_VALGRIND)
    add_custom_target(bench-callgrind
      COMMAND ${Python3_EXECUTABLE} ${_icub_bench_table} --bench $<TARGET_FILE:model_bench>
              --callgrind --markdown ${CMAKE_CURRENT_BINARY_DIR}/model_bench_callgrind.md
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
      COMMENT "Counting model_bench's instructions per call under callgrind"
      USES_TERMINAL
      VERBATIM)
    add_dependencies(bench-callgrind model_bench)
  endif()

  # Every benchmark runs once and gives a finite time; timing is never a pass/fail test here.
  add_test(NAME bench.model_smoke
           COMMAND ${Python3_EXECUTABLE} ${_icub_bench_table}
                   --bench $<TARGET_FILE:model_bench> --smoke --min-time 0.01
                   --expect-oracles ${_icub_bench_oracles}
                   --json ${CMAKE_CURRENT_BINARY_DIR}/model_bench_smoke.json)
else()
  message(WARNING "tests/bench: no Python 3 interpreter: no bench-table target; "
                  "bench.model_smoke runs model_bench without checking its output")
  add_test(NAME bench.model_smoke COMMAND model_bench --benchmark_min_time=0.01)
endif()
set_tests_properties(bench.model_smoke PROPERTIES LABELS bench-smoke TIMEOUT 300)

# The simulator standing on 8 contacts beside MuJoCo with its own contacts (sim_bench.cpp):
#   sim_bench                  the benchmark binary (Google Benchmark flags, --icub_iterations)
#   bench-sim-table            builds and runs it and prints the real-time factors, also written
#                              to <build>/tests/bench/sim_bench_table.md
#   bench-sim-callgrind        instructions per controller period under valgrind
#   ctest -L bench-smoke       bench.sim_smoke runs it once, briefly: no timing thresholds
add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE icub_sim benchmark::benchmark icub_flags)
if(_icub_bench_oracles)
  target_link_libraries(sim_bench PRIVATE icub_oracle_models)
  target_compile_definitions(sim_bench PRIVATE ICUB_BENCH_ORACLES=1)
else()
  target_compile_definitions(sim_bench PRIVATE ICUB_BENCH_ORACLES=0)
endif()

set(_icub_sim_bench_table ${CMAKE_CURRENT_SOURCE_DIR}/sim_bench_table.py)
if(Python3_Interpreter_FOUND)
  add_custom_target(bench-sim-table
    COMMAND ${Python3_EXECUTABLE} ${_icub_sim_bench_table}
            --bench $<TARGET_FILE:sim_bench>
            --repetitions ${ICUB_BENCH_REPETITIONS} --min-time ${ICUB_BENCH_MIN_TIME}
            --json ${CMAKE_CURRENT_BINARY_DIR}/sim_bench.json
            --markdown ${CMAKE_CURRENT_BINARY_DIR}/sim_bench_table.md
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    COMMENT "Running sim_bench (${ICUB_BENCH_REPETITIONS} repetitions) and printing the table"
    USES_TERMINAL
    VERBATIM)
  add_dependencies(bench-sim-table sim_bench)
  if(ICUB_VALGRIND)
    add_custom_target(bench-sim-callgrind
      COMMAND ${Python3_EXECUTABLE} ${_icub_sim_bench_table} --bench $<TARGET_FILE:sim_bench>
              --callgrind --markdown ${CMAKE_CURRENT_BINARY_DIR}/sim_bench_callgrind.md
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
      COMMENT "Counting sim_bench's instructions per controller period under callgrind"
      USES_TERMINAL
      VERBATIM)
    add_dependencies(bench-sim-callgrind sim_bench)
  endif()
  add_test(NAME bench.sim_smoke
           COMMAND ${Python3_EXECUTABLE} ${_icub_sim_bench_table}
                   --bench $<TARGET_FILE:sim_bench> --smoke --min-time 0.01
                   --expect-oracles ${_icub_bench_oracles}
                   --json ${CMAKE_CURRENT_BINARY_DIR}/sim_bench_smoke.json)
else()
  add_test(NAME bench.sim_smoke COMMAND sim_bench --benchmark_min_time=0.01)
endif()
set_tests_properties(bench.sim_smoke PROPERTIES LABELS bench-smoke TIMEOUT 300)

# The momentum controller (control_bench.cpp): the contact-wrench QP, one foot (6 variables,
# 12 rows) and two feet (12, 24), cold and warm started, on synthetic problems; one whole
# controller tick and its estimator and wrench-problem stages, replaying SensorStates recorded
# from the controller balancing the simulator (two feet, the set-up sequence, one foot):
#   control_bench              the benchmark binary (Google Benchmark flags, --icub_iterations)
#   bench-control-table        builds and runs it and prints the table, also written to
#                              <build>/tests/bench/control_bench_table.md
#   bench-control-callgrind    instructions per tick / solve under valgrind
#   ctest -L bench-smoke       bench.control_smoke runs it once, briefly (the binary exits 1
#                              unless every problem of its QP set is optimal and the recorded
#                              sequence replays identically): no timing thresholds
add_executable(control_bench control_bench.cpp)
target_link_libraries(control_bench
  PRIVATE icub_control icub_sim icub_sim_scenario icub_test_support benchmark::benchmark
          icub_flags)

set(_icub_control_bench_table ${CMAKE_CURRENT_SOURCE_DIR}/control_bench_table.py)
if(Python3_Interpreter_FOUND)
  add_custom_target(bench-control-table
    COMMAND ${Python3_EXECUTABLE} ${_icub_control_bench_table}
            --bench $<TARGET_FILE:control_bench>
            --repetitions ${ICUB_BENCH_REPETITIONS} --min-time ${ICUB_BENCH_MIN_TIME}
            --json ${CMAKE_CURRENT_BINARY_DIR}/control_bench.json
            --markdown ${CMAKE_CURRENT_BINARY_DIR}/control_bench_table.md
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    COMMENT "Running control_bench (${ICUB_BENCH_REPETITIONS} repetitions) and printing the table"
    USES_TERMINAL
    VERBATIM)
  add_dependencies(bench-control-table control_bench)
  if(ICUB_VALGRIND)
    add_custom_target(bench-control-callgrind
      COMMAND ${Python3_EXECUTABLE} ${_icub_control_bench_table}
              --bench $<TARGET_FILE:control_bench>
              --callgrind --markdown ${CMAKE_CURRENT_BINARY_DIR}/control_bench_callgrind.md
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
      COMMENT "Counting control_bench's instructions per tick and per solve under callgrind"
      USES_TERMINAL
      VERBATIM)
    add_dependencies(bench-control-callgrind control_bench)
  endif()
  add_test(NAME bench.control_smoke
           COMMAND ${Python3_EXECUTABLE} ${_icub_control_bench_table}
                   --bench $<TARGET_FILE:control_bench> --smoke --min-time 0.01
                   --json ${CMAKE_CURRENT_BINARY_DIR}/control_bench_smoke.json)
else()
  add_test(NAME bench.control_smoke COMMAND control_bench --benchmark_min_time=0.01)
endif()
set_tests_properties(bench.control_smoke PROPERTIES LABELS bench-smoke TIMEOUT 300)

# The stepping references' inverse kinematics (ik_bench.cpp, control/leg_ik.hpp): one leg, both
# legs and the base for a CoM along one step at 1 kHz, warm (from the previous tick's solution)
# and cold (from the home posture):
#   ik_bench                   the benchmark binary (Google Benchmark flags, --icub_iterations)
#   bench-ik                   builds and runs it, ICUB_BENCH_REPETITIONS repetitions, and prints
#                              the mean, median and spread of each
#   ctest -L bench-smoke       bench.ik_smoke runs it once, briefly (the binary exits 1 unless
#                              every tick of its set converges from both starts): no timing
#                              thresholds
add_executable(ik_bench ik_bench.cpp)
target_link_libraries(ik_bench PRIVATE icub_control benchmark::benchmark icub_flags)
add_custom_target(bench-ik
  COMMAND $<TARGET_FILE:ik_bench> --benchmark_repetitions=${ICUB_BENCH_REPETITIONS}
          --benchmark_min_time=${ICUB_BENCH_MIN_TIME} --benchmark_report_aggregates_only=true
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  COMMENT "Running ik_bench (${ICUB_BENCH_REPETITIONS} repetitions)"
  USES_TERMINAL
  VERBATIM)
add_dependencies(bench-ik ik_bench)
add_test(NAME bench.ik_smoke COMMAND ik_bench --benchmark_min_time=0.01)
set_tests_properties(bench.ik_smoke PROPERTIES LABELS bench-smoke TIMEOUT 300)

# The CAN layer per cycle (can_bench.cpp): decode, setpoint encode, the host's read() and
# write() over the default topology's nine virtual buses, a whole lockstep cycle.
#   can_bench                  the benchmark binary (Google Benchmark flags, --icub_iterations)
#   ctest -L bench-smoke       bench.can_smoke runs it once, briefly: no timing thresholds
add_executable(can_bench can_bench.cpp)
target_link_libraries(can_bench PRIVATE icub_firmware_if icub_can_transport icub_sil_boards icub_sil_fault_transport
                      benchmark::benchmark icub_flags)
add_test(NAME bench.can_smoke COMMAND can_bench --benchmark_min_time=0.01)
set_tests_properties(bench.can_smoke PROPERTIES LABELS bench-smoke TIMEOUT 300)

# The timing budget of the host period over CAN (SIL mode 1, hil/experiments/timing_budget.hpp): per-phase
# wall-clock percentiles, the sensor-to-setpoint latency, deadline misses (reports, never
# pass/fail; the stable assertions are tests/hil/experiments/timing_budget_test.cpp and hil.tick_instructions):
#   timing_bench               `icub-sil timing`'s options (hil/experiments/timing_options.hpp)
#   bench-timing               ICUB_BENCH_TIMING_REPEAT runs of the paper's experiment; the table,
#                              and <build>/tests/bench/timing.json
#   ctest -L bench-smoke       bench.timing_smoke: one run, no thresholds
if(TARGET icub_hil_timing)
  find_package(CLI11 CONFIG REQUIRED)
  set(ICUB_BENCH_TIMING_REPEAT 5 CACHE STRING "Runs of the push experiment for bench-timing")
  add_executable(timing_bench timing_bench.cpp)
  target_link_libraries(timing_bench PRIVATE icub_hil_timing CLI11::CLI11 icub_flags)
  add_custom_target(bench-timing
    COMMAND $<TARGET_FILE:timing_bench> --repeat ${ICUB_BENCH_TIMING_REPEAT}
            --json ${CMAKE_CURRENT_BINARY_DIR}/timing.json
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    COMMENT "Running the timing budget (${ICUB_BENCH_TIMING_REPEAT} runs of the push experiment)"
    USES_TERMINAL
    VERBATIM)
  add_dependencies(bench-timing timing_bench)
  add_test(NAME bench.timing_smoke
           COMMAND timing_bench --quiet --json ${CMAKE_CURRENT_BINARY_DIR}/timing_smoke.json)
  set_tests_properties(bench.timing_smoke PROPERTIES LABELS bench-smoke TIMEOUT 300)
endif()
