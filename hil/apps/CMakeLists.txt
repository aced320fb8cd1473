# hil/apps/: the programs and the commands that are not experiments.

icub_add_library(icub_hil_bus_load_command SOURCES bus_load_command.cpp DEPS icub_firmware_if)

# The `preflight` and `interfaces` commands (docs/DEPLOYMENT.md).
icub_add_library(icub_hil_preflight_command SOURCES preflight_command.cpp DEPS icub_hil_preflight)

icub_add_library(icub_hil_robot_command SOURCES robot_command.cpp
                 DEPS icub_hil_preflight_command icub_hil_realtime_runner icub_can_transport
                      icub_hil_robot_config)

# `print-config`: the effective robot configuration as YAML.
icub_add_library(icub_hil_print_config_command SOURCES print_config_command.cpp
                 DEPS icub_hil_robot_config)

# icub-sil's own sources as objects, so that the static build for the vcan guest (tests/vcan)
# links the same objects instead of compiling icub_sil.cpp (CLI11: 20 s) twice.
set(ICUB_SIL_LIBRARIES icub_model icub_control icub_sim icub_sim_scenario icub_hil_sim_command
    icub_hil_balance_command icub_hil_push_experiment icub_hil_bus_load_command
    icub_hil_preflight_command icub_hil_robot_command icub_hil_print_config_command
    icub_hil_fault_matrix icub_hil_timing
    icub_hil_sil CLI11::CLI11)
add_library(icub_sil_main OBJECT icub_sil.cpp model_summary.cpp)
target_link_libraries(icub_sil_main PRIVATE ${ICUB_SIL_LIBRARIES} icub_flags)
add_executable(icub-sil $<TARGET_OBJECTS:icub_sil_main>)
target_link_libraries(icub-sil PRIVATE ${ICUB_SIL_LIBRARIES} icub_flags)
set_target_properties(icub-sil PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
