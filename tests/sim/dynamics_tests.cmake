# Dynamics fidelity of the simulator (included by tests/sim/CMakeLists.txt): conservation
# identities and convergence, gravity, push impulse, contact wrenches (unit); the simulator
# beside MuJoCo 2.2.2 (oracle, needs tests/model/oracle's icub_oracle_models).
icub_add_test(sim_dynamics_test SOURCES dynamics_test.cpp DEPS icub_sim LABELS unit)
if(TARGET icub_oracle_models)
  icub_add_test(sim_mujoco_test SOURCES mujoco_sim_test.cpp DEPS icub_sim icub_oracle_models
                LABELS oracle)
endif()
