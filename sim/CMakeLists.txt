# sim/: the rigid-body simulator of iCub (Eigen only), its sensors, and, apart from the core,
# the scenario files (yaml-cpp) and the virtual CAN boards that speak firmware_if's protocol.
icub_add_library(icub_sim
  SOURCES simulator.cpp crane.cpp contact.cpp posture_hold.cpp sensors.cpp model_mismatch.cpp fall_detector.cpp
  DEPS icub_model)

find_package(yaml-cpp REQUIRED)
icub_add_library(icub_sim_scenario SOURCES scenario.cpp DEPS icub_sim icub_firmware_if yaml-cpp)

# The joint, strain and inertial boards on the CAN buses of a topology ([M5]).
icub_add_library(icub_sim_boards SOURCES virtual_boards.cpp
                 DEPS icub_sim icub_can_protocol icub_firmware_if)
