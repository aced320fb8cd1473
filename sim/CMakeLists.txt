# sim/: the rigid-body simulator of iCub (Eigen only), its sensors, and, apart from the core,
# the scenario files (the YAML reader of firmware_if/yaml_reader.hpp).
icub_add_library(icub_sim
  SOURCES simulator.cpp crane.cpp contact.cpp posture_hold.cpp sensors.cpp model_mismatch.cpp fall_detector.cpp
          standing.cpp
  DEPS icub_model)

icub_add_library(icub_sim_scenario SOURCES scenario.cpp scenario_dump.cpp DEPS icub_sim icub_config_yaml)

icub_install_headers(EXCLUDE scenarios)
icub_install_data(sim/scenarios PATTERN "*.yaml")
