# Simulator tests (sim/): dynamics fidelity, MuJoCo beside it, sensors, scenarios, standing, drop,
# determinism. Labels: unit (also under ASan), sim (longer runs, release only), oracle (MuJoCo).

# Conservation identities and convergence, gravity, push impulse, contact wrenches; the
# simulator beside MuJoCo 2.2.2 (needs tests/model/oracle's icub_oracle_models).
icub_add_test(sim_dynamics_test SOURCES dynamics_test.cpp DEPS icub_sim LABELS unit)
if(TARGET icub_oracle_models)
  icub_add_test(sim_mujoco_test SOURCES mujoco_sim_test.cpp DEPS icub_sim icub_oracle_models
                LABELS oracle)
endif()

# Sensor models (sim/sensors.hpp): F/T and IMU physics, noise statistics, determinism, no heap.
icub_add_test(sensors_test SOURCES sensors_test.cpp DEPS icub_sim LABELS unit)

# Scenarios, standing, drop, determinism; the example scenarios are read from the source tree.
# Runs of several simulated seconds that are too slow
# under ASan (label unit) are labelled sim and have a short variant labelled unit.
set(ICUB_SCENARIO_DIR "${PROJECT_SOURCE_DIR}/sim/scenarios")

icub_add_test(scenario_test SOURCES scenario_test.cpp DEPS icub_sim icub_sim_scenario LABELS unit)
icub_add_test(drop_test SOURCES drop_test.cpp DEPS icub_sim icub_sim_scenario LABELS unit)
icub_add_test(standing_test SOURCES standing_test.cpp DEPS icub_sim icub_sim_scenario LABELS sim)
icub_add_test(standing_short_test SOURCES standing_test.cpp DEPS icub_sim icub_sim_scenario
              LABELS unit)
target_compile_definitions(standing_short_test PRIVATE ICUB_STANDING_SHORT=1)
# The standing monitor (sim/standing.hpp): each condition, the speed window, the posture hold.
icub_add_test(standing_monitor_test SOURCES standing_monitor_test.cpp
              DEPS icub_sim icub_sim_scenario LABELS unit)
icub_add_test(determinism_test SOURCES determinism_test.cpp
              DEPS icub_sim icub_sim_scenario icub_hil_sim_command LABELS unit)
foreach(t scenario_test drop_test standing_test standing_short_test standing_monitor_test
        determinism_test)
  if(TARGET ${t})
    target_compile_definitions(${t} PRIVATE ICUB_SCENARIO_DIR="${ICUB_SCENARIO_DIR}")
  endif()
endforeach()

# The long determinism run also runs the icub-sil executable twice.
if(TARGET icub-sil AND ICUB_BUILD_SIM_TESTS)
  icub_add_test(determinism_long_test SOURCES determinism_test.cpp
                DEPS icub_sim icub_sim_scenario icub_hil_sim_command LABELS sim)
  target_compile_definitions(determinism_long_test PRIVATE ICUB_DETERMINISM_LONG=1
                             ICUB_SCENARIO_DIR="${ICUB_SCENARIO_DIR}"
                             ICUB_SIL_PATH="$<TARGET_FILE:icub-sil>")
  add_dependencies(determinism_long_test icub-sil)
endif()

# The start-up crane (sim/crane.hpp): hanging at rest, lowering onto the feet, determinism, off by
# default bit for bit, configuration errors.
icub_add_test(crane_test SOURCES crane_test.cpp DEPS icub_sim LABELS unit)

# A state that leaves physics stops the simulation, and the sim command says where.
icub_add_test(divergence_test SOURCES divergence_test.cpp
              DEPS icub_sim icub_sim_scenario icub_hil_sim_command LABELS unit)
