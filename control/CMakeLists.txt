# control/: the controller, pure computation over model/ (no firmware_if, sim or hil). [M3], [M4]
# Sources are added as the stages land.
icub_add_library(icub_control INTERFACE DEPS icub_model)
