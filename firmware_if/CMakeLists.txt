# firmware_if/: the CAN protocol codec (pure encode/decode), later the topology, transports and
# the robot interface. [M5]
icub_add_library(icub_firmware_if SOURCES protocol.cpp DEPS icub_model)
