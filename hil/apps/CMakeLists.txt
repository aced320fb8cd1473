# hil/apps/: the programs and the commands that are not experiments.
icub_install_headers(EXCLUDE model_summary.hpp)  # model_summary: icub-sil's own

# The programs' --version line (the generated icub_version.hpp).
icub_add_library(icub_hil_program_version SOURCES program_version.cpp DEPS icub_version)

icub_add_library(icub_hil_bus_load_command SOURCES bus_load_command.cpp
                 DEPS icub_firmware_if icub_json_report)

# The `preflight` and `interfaces` commands (docs/DEPLOYMENT.md).
icub_add_library(icub_hil_preflight_command SOURCES preflight_command.cpp DEPS icub_hil_preflight)

# `icub-controller run`: the controller on the topology's buses (SocketCAN or shared memory),
# in real time, optionally following a supervisor.
icub_add_library(icub_hil_robot_command SOURCES robot_command.cpp
                 DEPS icub_hil_preflight_command icub_hil_realtime_runner icub_hil_supervisor
                      icub_can_transport icub_hil_robot_config)

# `print-config`: the effective robot configuration as YAML.
icub_add_library(icub_hil_print_config_command SOURCES print_config_command.cpp
                 DEPS icub_hil_robot_config)

# icub-controller, the program for the robot's control PC: no simulator, no simulated boards, no
# fault injection, no experiments (tests/hil/apps checks its symbols).
set(ICUB_CONTROLLER_LIBRARIES icub_hil_robot_command icub_hil_preflight_command
    icub_hil_bus_load_command icub_hil_print_config_command icub_hil_program_version CLI11::CLI11)
add_library(icub_controller_main OBJECT icub_controller.cpp)
target_link_libraries(icub_controller_main PRIVATE ${ICUB_CONTROLLER_LIBRARIES} icub_flags)
add_executable(icub-controller $<TARGET_OBJECTS:icub_controller_main>)
target_link_libraries(icub-controller PRIVATE ${ICUB_CONTROLLER_LIBRARIES} icub_flags)
icub_install_program(icub-controller)

# icub-sil's own sources as objects, so that the static build for the vcan guest (tests/vcan)
# links the same objects instead of compiling icub_sil.cpp (CLI11: 20 s) twice.
set(ICUB_SIL_LIBRARIES icub_model icub_control icub_sim icub_sim_scenario icub_hil_sim_command
    icub_hil_balance_command icub_hil_push_experiment icub_hil_fault_matrix icub_hil_timing
    icub_hil_sil icub_hil_program_version CLI11::CLI11)
add_library(icub_sil_main OBJECT icub_sil.cpp model_summary.cpp)
target_link_libraries(icub_sil_main PRIVATE ${ICUB_SIL_LIBRARIES} icub_flags)
add_executable(icub-sil $<TARGET_OBJECTS:icub_sil_main>)
# The SIL modes 2 and 3 start icub-controller from icub-sil's folder.
add_dependencies(icub-sil icub-controller)
target_link_libraries(icub-sil PRIVATE ${ICUB_SIL_LIBRARIES} icub_flags)
icub_install_program(icub-sil)
