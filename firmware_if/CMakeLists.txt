# firmware_if/: CAN protocol, topology and transports. [M5]
icub_add_library(icub_firmware_if INTERFACE DEPS icub_model)
