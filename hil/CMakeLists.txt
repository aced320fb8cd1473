# hil/: everything above the controller and the CAN layer, in folders by where the code runs:
#   runtime/      the control PC: the controller node, the real-time runner, telemetry, the stop
#                 signals, pre-flight checks and privileges (never sim/ or sil/)
#   sil/          simulation only: the plant node, the loops and the process links of the SIL
#                 modes, the simulated boards, the fault-injecting transport and fault scenarios
#   experiments/  push recovery, balance, sweeps, the fault matrix, the timing budget, their reports
#   apps/         the programs and the commands that are not experiments
#   plots/        the plot tools (Python, read a CSV)
# With ICUB_BUILD_APPS off (the asan-ubsan preset, whose unit tests need only the runtime, the
# in-process loop and the sim command) the programs and most experiment libraries are not built.
find_package(CLI11 CONFIG REQUIRED)
find_package(Python3 COMPONENTS Interpreter)
find_package(Threads REQUIRED)
icub_install_data(hil/plots PATTERN "*.py")
add_subdirectory(runtime)
add_subdirectory(sil)
add_subdirectory(experiments)
if(ICUB_BUILD_APPS)
  add_subdirectory(apps)
endif()
