# Oracle tests: our model against KDL 1.5 (kdl_parser) and MuJoCo 2.2.2, libraries written
# independently of this project. icub_oracle_models (tests/tools/oracle_models.cpp) loads the reduced URDF into both and
# maps the conventions; the benchmarks link it too.
#
# Neither package's CMake config is usable as installed by Debian, hence the direct look-ups.
find_package(orocos_kdl REQUIRED)  # variables only: orocos_kdl_LIBRARIES, orocos_kdl_INCLUDE_DIRS
find_package(tinyxml2 REQUIRED)    # imported target tinyxml2::tinyxml2 (URDF text edits)

# kdl_parser's catkin CMake config drags in urdf -> pluginlib -> ament_cmake, which needs the
# Python module ament_package at configure time. The shared library needs none of that (its
# dependencies are DT_NEEDED), so find the library and header directly.
find_library(ICUB_KDL_PARSER_LIBRARY NAMES kdl_parser REQUIRED)
find_path(ICUB_KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp REQUIRED)
# Debian's MuJoCo 2.2.2 CMake config lists a missing /usr/include/libqhull_r/ on its imported
# target (a CMake error) and wants OpenGL; the headers and library are all we need.
find_library(ICUB_MUJOCO_LIBRARY NAMES mujoco REQUIRED)
find_path(ICUB_MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)

add_library(icub_oracle_models STATIC ${PROJECT_SOURCE_DIR}/tests/tools/oracle_models.cpp)
target_include_directories(icub_oracle_models PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(icub_oracle_models SYSTEM PUBLIC
  ${orocos_kdl_INCLUDE_DIRS} ${ICUB_KDL_PARSER_INCLUDE_DIR} ${ICUB_MUJOCO_INCLUDE_DIR})
target_link_libraries(icub_oracle_models
  PUBLIC icub_model ${ICUB_MUJOCO_LIBRARY} ${orocos_kdl_LIBRARIES}
  PRIVATE ${ICUB_KDL_PARSER_LIBRARY} tinyxml2::tinyxml2 icub_flags)
target_compile_definitions(icub_oracle_models PRIVATE
  ICUB_REDUCED_URDF_PATH="${ICUB_REDUCED_URDF}"
  ICUB_REFERENCE_DIR="${ICUB_REFERENCE_DIR}")

icub_add_test(kdl_oracle_test SOURCES ../kdl_oracle_test.cpp DEPS icub_oracle_models LABELS oracle)
icub_add_test(mujoco_oracle_test SOURCES ../mujoco_oracle_test.cpp DEPS icub_oracle_models
              LABELS oracle)
