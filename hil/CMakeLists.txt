# hil/: executables and the real-time runner. Until the SIL exists [M6], icub-sil prints the model
# by default; `icub-sil sim` runs simulator scenarios. The scenario command is a library so that
# tests run its code path (tests/sim/determinism_test.cpp).
find_package(CLI11 CONFIG REQUIRED)
icub_add_library(icub_hil_sim_command SOURCES sim_command.cpp DEPS icub_sim icub_sim_scenario)
add_executable(icub-sil main.cpp model_summary.cpp)
target_link_libraries(icub-sil PRIVATE icub_model icub_control icub_sim icub_sim_scenario
                      icub_hil_sim_command icub_flags CLI11::CLI11)
