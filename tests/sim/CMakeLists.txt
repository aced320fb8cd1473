# Simulator tests. Each part's tests are listed in its own file while the parts are written in
# parallel; they are merged here afterwards.
include(${CMAKE_CURRENT_SOURCE_DIR}/scenario_tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/sensor_tests.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/dynamics_tests.cmake OPTIONAL)
