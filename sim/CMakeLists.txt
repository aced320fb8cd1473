# sim/: the rigid-body simulator of iCub and (later, [M5]) its virtual boards.
icub_add_library(icub_sim SOURCES simulator.cpp contact.cpp posture_hold.cpp DEPS icub_model)
