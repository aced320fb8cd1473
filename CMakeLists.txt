# iCub stepping push recovery: a deterministic, allocation-free, fixed-step controller.
cmake_minimum_required(VERSION 3.25)
project(icub_push_recovery VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ICUB_WERROR "Treat warnings in the project's own code as errors" ON)
option(ICUB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ICUB_BUILD_TESTS "Build the test suite" ON)
option(ICUB_BUILD_BENCHMARKS "Build the benchmarks in tests/bench" ON)
option(ICUB_ORACLES "Build the KDL and MuJoCo oracle tests and benchmarks" ON)
option(ICUB_BUILD_SIM_TESTS "Build the tests labelled sim (seconds of simulated time)" ON)
option(ICUB_BUILD_APPS "Build icub-sil and the command libraries behind it (hil/)" ON)
# Host tools (URDF generator, oracles) are not built when cross-compiling the embedded libraries.
if(CMAKE_CROSSCOMPILING)
  set(_icub_host_default OFF)
else()
  set(_icub_host_default ON)
endif()
option(ICUB_BUILD_GENERATOR "Build the URDF-to-C++ model generator (needs urdfdom)" ${_icub_host_default})
option(ICUB_BUILD_HOST_TOOLS "Build executables, tests and the non-embedded folders" ${_icub_host_default})
set(ICUB_MODEL_URDF "" CACHE FILEPATH
    "Generate the model from this URDF at build time instead of using the committed iCub model")
set(ICUB_REFERENCE_DIR "${CMAKE_SOURCE_DIR}/../shared/reference/icub" CACHE PATH
    "Folder holding the public iCub reference URDF (test data; never committed)")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_SOURCE_DIR}/toolchain/cmake")
include(IcubFlags)
include(IcubInstall)
icub_add_version_header()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_subdirectory(model)
add_subdirectory(control)
if(ICUB_BUILD_HOST_TOOLS)
  add_subdirectory(firmware_if)
  add_subdirectory(sim)
  add_subdirectory(hil)
  if(ICUB_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
  endif()
endif()

# The documentation (README's links kept: the repository's paths under the doc directory), the
# model's source, authors and licence, the control PC's units and bring-up script; then the
# package of every library above.
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
install(FILES docs/design.md docs/decisions.md docs/results.md docs/DEPLOYMENT.md docs/FAULTS.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs COMPONENT runtime)
install(FILES firmware_if/PROTOCOL.md DESTINATION ${CMAKE_INSTALL_DOCDIR}/firmware_if
        COMPONENT runtime)
install(FILES model/generated/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR}/model/generated
        COMPONENT runtime)
if(TARGET icub-sil)
  icub_install_units()
endif()
icub_install_package()
