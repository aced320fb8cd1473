# control/: the controller, pure computation over model/ (no firmware_if, sim or hil).
icub_add_library(icub_control
  SOURCES
    contact_wrench_problem.cpp
    controller.cpp
    estimator.cpp
    foot_placement.cpp
    ft_calibration.cpp
    leg_ik.cpp
    step_plan.cpp
    step_trigger.cpp
    support_polygon.cpp
    swing_trajectory.cpp
    whole_body_torques.cpp
  DEPS icub_model)
icub_install_headers()
