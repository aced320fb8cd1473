# Sensor models (sim/sensors.hpp): F/T and IMU physics, noise statistics, determinism, no heap.
icub_add_test(sensors_test SOURCES sensors_test.cpp DEPS icub_sim LABELS unit)
