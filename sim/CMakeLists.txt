# sim/: the rigid-body simulator of iCub and its virtual boards. [M2]
icub_add_library(icub_sim INTERFACE DEPS icub_model icub_firmware_if)
