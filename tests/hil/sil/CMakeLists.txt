# tests/hil/sil: the tests of hil/sil/. Label sim: seconds of simulated time, release only.

# SIL mode 1: the paper's experiment over CAN, bit-identical logs, the logical latency, no heap.
icub_add_test(can_loop_test SOURCES can_loop_test.cpp DEPS icub_hil_push_experiment LABELS sim)
if(TARGET can_loop_test)
  target_compile_definitions(can_loop_test PRIVATE
    ICUB_HIL_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/hil/experiments/scenarios")
endif()


# The fault scenario files (hil/experiments/faults/*.yaml, docs/FAULTS.md): every shipped file loads and
# covers the fault list; bad files name file, line, field and expectation.
icub_add_test(fault_scenario_test SOURCES fault_scenario_test.cpp DEPS icub_hil_fault_scenario
              LABELS unit)
if(TARGET fault_scenario_test)
  target_compile_definitions(fault_scenario_test PRIVATE
    ICUB_HIL_FAULTS_DIR="${PROJECT_SOURCE_DIR}/hil/experiments/faults")
endif()

# SIL mode 2 (hil/sil/sil_modes.hpp): the paper's experiment with the plant and the controller in two
# processes over the cross-process virtual buses, paced in real time (~10 s of wall time; the one
# such run); `icub-sil sil` exits 0 only if the plant judged the robot recovered. Label paced:
# its outcome depends on wall-clock scheduling (docs/decisions.md), so the release suite leaves
# it out; `ctest --preset paced` runs it, on a quiet host or a control PC.
if(TARGET icub-sil)
  add_test(NAME SilPaced.ThePaperExperimentRecovers
           COMMAND $<TARGET_FILE:icub-sil> sil --mode paced
                   ${PROJECT_SOURCE_DIR}/hil/experiments/scenarios/paper_push_recovery.yaml --quiet)
  # RUN_SERIAL: real time; other tests running beside it would starve it.
  set_tests_properties(SilPaced.ThePaperExperimentRecovers PROPERTIES LABELS paced TIMEOUT 120
                       RUN_SERIAL TRUE)
endif()

# The plant's hanging start (the crane start-up) over the default topology's virtual buses with a
# hand-written host: homing by POSITION_MOVE, lowering onto the feet; the standing start kept.
icub_add_test(plant_node_test SOURCES plant_node_test.cpp DEPS icub_hil_can_loop LABELS sim)

# The fault injector on the lockstep SIL: a frame fault's end leaves the others; a babbling node
# on the IMU bus detected within the silent-board bound.
icub_add_test(fault_injector_test SOURCES fault_injector_test.cpp DEPS icub_hil_fault_injector
              LABELS sim)

# The fault-injecting transport and the babbling node, over the virtual bus.
icub_add_test(fault_transport_test SOURCES fault_transport_test.cpp
              DEPS icub_sil_fault_transport icub_can_protocol LABELS unit)

# The virtual joint board's position mode (POSITION_MOVE, the PID's integral) and the hand-over
# of setpoints stored in position mode to torque mode, on a one-joint pendulum over a virtual bus.
icub_add_test(virtual_boards_test SOURCES virtual_boards_test.cpp
              DEPS icub_sil_boards icub_can_transport LABELS unit)

# After the safe stop on one foot: the boards' position hold keeps the robot standing (the fall
# detector seconds later); controller overruns below and beyond the boards' watchdog; a board that
# cannot switch does not fail the stop.
icub_add_test(can_loop_stop_test SOURCES can_loop_stop_test.cpp DEPS icub_hil_can_loop LABELS sim)

# `icub-sil sil` supervising its processes in SIL mode 2 (short runs, a few seconds each): SIGTERM,
# the timeout, a child killed, a ring head written from outside, a second run of a live session,
# a killed run's segments reclaimed; no process or shared memory segment left after any.
if(TARGET icub-sil AND TARGET icub-controller)
  icub_add_test(sil_supervision_test SOURCES sil_supervision_test.cpp DEPS icub_can_transport
                LABELS sil)
  target_compile_definitions(sil_supervision_test PRIVATE
    ICUB_SIL_PATH="$<TARGET_FILE:icub-sil>")
  add_dependencies(sil_supervision_test icub-sil icub-controller)
endif()
