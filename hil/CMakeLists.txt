# hil/: executables and the real-time runner. Until the SIL over CAN exists [M6], icub-sil runs
# the balancing controller around the simulator in one process by default (`icub-sil balance`);
# `icub-sil sim` runs simulator scenarios, `icub-sil model-summary` prints the model. The commands
# are libraries so that tests run their code paths (tests/sim/determinism_test.cpp,
# tests/hil/balance_command_test.cpp).
find_package(CLI11 CONFIG REQUIRED)
find_package(Python3 COMPONENTS Interpreter)

# The in-process closed loop (header only: the controller's tests and benchmarks use it too).
icub_add_library(icub_hil_inprocess INTERFACE DEPS icub_control icub_sim icub_sim_scenario)

icub_add_library(icub_hil_sim_command SOURCES sim_command.cpp DEPS icub_sim icub_sim_scenario)
# Output files, temporary CSVs and the plot scripts (run with the interpreter found here; without
# one, --plot warns).
icub_add_library(icub_hil_run_files SOURCES run_files.cpp DEPS icub_control)
target_compile_definitions(icub_hil_run_files PRIVATE
  ICUB_HIL_SCRIPT_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
if(Python3_Interpreter_FOUND)
  target_compile_definitions(icub_hil_run_files PRIVATE ICUB_PYTHON3="${Python3_EXECUTABLE}")
else()
  message(WARNING "hil: no Python 3 interpreter: the commands' --plot will only warn")
endif()

icub_add_library(icub_hil_balance_command SOURCES balance_command.cpp
                 DEPS icub_hil_inprocess icub_hil_run_files)

icub_add_library(icub_hil_push_experiment SOURCES push_experiment.cpp push_runner.cpp
                 push_recovery_command.cpp push_sweep_command.cpp DEPS icub_hil_inprocess icub_hil_run_files)

add_executable(icub-sil main.cpp model_summary.cpp)
target_link_libraries(icub-sil PRIVATE icub_model icub_control icub_sim icub_sim_scenario
                      icub_hil_sim_command icub_hil_balance_command
                      icub_hil_push_experiment icub_flags CLI11::CLI11)
