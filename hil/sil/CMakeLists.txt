# hil/sil/: simulation only. The simulated boards, the fault-injecting transport, the plant node,
# the loops of SIL mode 1 and the two processes of SIL modes 2-4.
icub_install_headers()

# The joint, strain and inertial boards on the CAN buses of a topology.
icub_add_library(icub_sil_boards SOURCES virtual_boards.cpp
                 DEPS icub_sim icub_can_protocol icub_firmware_if)

# The fault-injecting decorator of a transport and the babbling node.
icub_add_library(icub_sil_fault_transport SOURCES fault_transport.cpp DEPS icub_can_transport)

# The in-process closed loop without CAN (header only: the controller's tests and benchmarks use
# it too).
icub_add_library(icub_hil_inprocess INTERFACE DEPS icub_control icub_sim icub_sim_scenario)

# SIL mode 1: the controller node, the simulator and the virtual boards on in-process virtual
# buses, in lockstep (CanLoop); the plant node on its own (PlantNode).
icub_add_library(icub_hil_can_loop SOURCES plant_node.cpp can_loop.cpp
                 DEPS icub_hil_inprocess icub_sil_boards icub_sil_fault_transport
                      icub_hil_controller_node icub_can_transport)

# Fault scenario files (experiments/faults/*.yaml, docs/FAULTS.md) and their injector on a loop.
icub_add_library(icub_hil_fault_scenario SOURCES fault_scenario.cpp
                 DEPS icub_firmware_if icub_config_yaml)
if(NOT ICUB_BUILD_APPS)
  return()
endif()
icub_add_library(icub_hil_fault_injector SOURCES fault_injector.cpp
                 DEPS icub_hil_can_loop icub_hil_fault_scenario)

# SIL modes 2-4 (sil_modes.hpp): the plant and the controller processes over the cross-process
# virtual buses or SocketCAN, paced or in lockstep, and `icub-sil sil` that starts both.
icub_add_library(icub_hil_sil SOURCES process_link.cpp plant_process.cpp controller_process.cpp
                 sil_command.cpp DEPS icub_hil_push_experiment icub_hil_realtime_runner
                 icub_hil_supervisor icub_hil_robot_config icub_config_yaml)
