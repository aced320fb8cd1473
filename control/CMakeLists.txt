# control/: the controller, pure computation over model/ (no firmware_if, sim or hil). [M3], [M4]
icub_add_library(icub_control INTERFACE DEPS icub_model)
