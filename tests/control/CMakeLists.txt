# Controller tests (control/). Labels: unit (also under ASan).
find_package(Python3 COMPONENTS Interpreter)

# The QP solver: hand-checked problems, >= 10,000 problems against cvxopt (qp_cvxopt_check.py,
# run once by the test; skipped when the interpreter cannot import numpy and cvxopt), warm start,
# no heap. One executable from four files, so that its Eigen-heavy compile spreads over the cores.
# Under the sanitizers only the hand-checked problems: the cvxopt comparison and the warm starts
# (random problems through the same solver code) take 100 s of the sanitised build's compile
# and run in the release stage.
set(_qp_sources qp_solver_test.cpp qp_test_problems.cpp)
if(NOT ICUB_SANITIZE)
  list(APPEND _qp_sources qp_solver_cvxopt_test.cpp qp_solver_warm_start_test.cpp)
endif()
icub_add_test(qp_solver_test SOURCES ${_qp_sources} DEPS icub_control LABELS unit)
target_compile_definitions(qp_solver_test PRIVATE
  ICUB_QP_CVXOPT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/qp_cvxopt_check.py")
if(Python3_Interpreter_FOUND)
  target_compile_definitions(qp_solver_test PRIVATE ICUB_PYTHON3="${Python3_EXECUTABLE}")
endif()

# The contact-wrench problem (eq. 5) and the torque problem (eq. 6) on their own.
icub_add_test(contact_wrench_problem_test SOURCES contact_wrench_problem_test.cpp DEPS icub_control
              LABELS unit)
icub_add_test(whole_body_torques_test SOURCES whole_body_torques_test.cpp DEPS icub_control
              LABELS unit)

# The state estimator against the simulator's truth through its sensor models (standing, motion,
# lift-off/touchdown, faults, no heap, config). Starts from sim::settled_standing_configuration.
icub_add_test(estimator_test SOURCES estimator_test.cpp DEPS icub_control icub_sim icub_sim_scenario
              LABELS unit)

# The foot F/T offset calibration of the crane start-up on synthetic sequences from the model:
# offsets recovered, tilted base, a loaded foot, motion and bad sources refused, no heap, the
# estimator's free-foot wrench after the correction.
icub_add_test(ft_calibration_test SOURCES ft_calibration_test.cpp DEPS icub_control LABELS unit)

# The balancing controller around the simulator (label sim: seconds of simulated time).
icub_add_test(balance_test SOURCES balance_test.cpp DEPS icub_control icub_sim icub_sim_scenario
              LABELS sim)

# Stepping from two feet in closed loop (label sim).
icub_add_test(two_feet_step_test SOURCES two_feet_step_test.cpp DEPS icub_control icub_sim
              icub_sim_scenario LABELS sim)

# The Controller's real-time and safety contract: no heap, faults, config errors (label unit).
icub_add_test(controller_test SOURCES controller_test.cpp DEPS icub_control icub_sim
              icub_sim_scenario LABELS unit)

# The tick observer's phase boundaries (control/tick_phases.hpp, for hil/experiments/timing_budget.hpp).
icub_add_test(tick_observer_test SOURCES tick_observer_test.cpp DEPS icub_control icub_sim
              icub_sim_scenario LABELS unit)

# The stepping geometry (paper III-A, III-B): eq. 7 and 8 and the capturability bounds by hand,
# the trigger's edge point, margin, hysteresis and debounce on seeded noise, the target clamp.
icub_add_test(capture_point_test SOURCES capture_point_test.cpp DEPS icub_control LABELS unit)
icub_add_test(step_trigger_test SOURCES step_trigger_test.cpp DEPS icub_control LABELS unit)
icub_add_test(foot_placement_test SOURCES foot_placement_test.cpp DEPS icub_control LABELS unit)
icub_add_test(step_plan_test SOURCES step_plan_test.cpp DEPS icub_control LABELS unit)

# The swing-foot reference of a step.
icub_add_test(swing_trajectory_test SOURCES swing_trajectory_test.cpp DEPS icub_control LABELS unit)

# The stepping references' inverse kinematics: random reachable targets, joint limits,
# unreachable and invalid inputs, the base for a CoM, no heap; and the minimum-jerk filter of the
# CoM reference against the min-jerk profile and the continuous system.
icub_add_test(leg_ik_test SOURCES leg_ik_test.cpp DEPS icub_control LABELS unit)
icub_add_test(min_jerk_filter_test SOURCES min_jerk_filter_test.cpp DEPS icub_control LABELS unit)

# The degradation when a foot F/T becomes unusable during the paper's push experiment
# (docs/FAULTS.md): the LIP placement and the kinematic touchdown, recovered, no safe stop.
if(TARGET icub_hil_push_experiment)
  icub_add_test(ft_degradation_test SOURCES ft_degradation_test.cpp
                DEPS icub_hil_push_experiment LABELS sim)
  if(TARGET ft_degradation_test)
    target_compile_definitions(ft_degradation_test PRIVATE
      ICUB_HIL_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/hil/experiments/scenarios")
  endif()
  # Lost sources: an arm joint, the IMU (balancing on), a leg joint (the safe stop's hold).
  icub_add_test(lost_sources_test SOURCES lost_sources_test.cpp
                DEPS icub_hil_push_experiment LABELS sim)
  if(TARGET lost_sources_test)
    target_compile_definitions(lost_sources_test PRIVATE
      ICUB_HIL_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/hil/experiments/scenarios")
  endif()
endif()
