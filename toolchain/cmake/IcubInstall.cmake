# What `cmake --install` puts where, and the exported CMake package icub_push_recovery:
#   <prefix>/bin/                                  the programs (icub_install_program)
#   <prefix>/lib/libicub_*.a                       the libraries (icub_add_library)
#   <prefix>/include/icub/{model,control,...}/     their headers, folders kept (icub_install_headers)
#   <prefix>/lib/cmake/icub_push_recovery/         find_package(icub_push_recovery CONFIG)
#   <prefix>/share/icub_push_recovery/             the data, laid out as the repository's folders
#                                                  (icub_install_data; hil/runtime/data_dir.hpp)
#   <prefix>/share/doc/icub_push_recovery/         the documentation and the model's licence
#   <prefix>/lib/systemd/system/                   the control PC's units, written for the prefix
#   <prefix>/libexec/icub_push_recovery/can-up.sh  their CAN bring-up script
# Two components: runtime (programs, data, documentation, units) for the control PC, development
# (libraries, headers, package) for programs built on the controller.
include_guard(GLOBAL)
include(GNUInstallDirs)

set(ICUB_PACKAGE_NAME icub_push_recovery)
set(ICUB_INSTALL_INCLUDEDIR "${CMAKE_INSTALL_INCLUDEDIR}/icub")
set(ICUB_INSTALL_DATADIR "${CMAKE_INSTALL_DATADIR}/${ICUB_PACKAGE_NAME}")
set(ICUB_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/${ICUB_PACKAGE_NAME}")
set(ICUB_INSTALL_HELPERDIR "${CMAKE_INSTALL_LIBEXECDIR}/${ICUB_PACKAGE_NAME}")
set(ICUB_INSTALL_SYSTEMD_UNITDIR "lib/systemd/system" CACHE STRING
    "Where the systemd units go, relative to the prefix (systemd reads /usr/local/lib/systemd/system)")

# The data directory as seen from the programs' directory, for the programs to find their data
# from their own location at run time (no absolute path compiled in unless an install directory
# is given as one).
if(IS_ABSOLUTE "${CMAKE_INSTALL_BINDIR}" OR IS_ABSOLUTE "${ICUB_INSTALL_DATADIR}")
  file(RELATIVE_PATH ICUB_DATADIR_FROM_BINDIR "${CMAKE_INSTALL_FULL_BINDIR}"
       "${CMAKE_INSTALL_FULL_DATADIR}/${ICUB_PACKAGE_NAME}")
else()
  file(RELATIVE_PATH ICUB_DATADIR_FROM_BINDIR "/prefix/${CMAKE_INSTALL_BINDIR}"
       "/prefix/${ICUB_INSTALL_DATADIR}")
endif()

# The build tree's data directory is the source tree: the programs and tests of this build find it
# through this marker, searched from their own directory upwards (never installed).
file(WRITE "${PROJECT_BINARY_DIR}/icub_data_dir.txt" "${PROJECT_SOURCE_DIR}\n")

# Aggregate targets: icub_programs builds every program (what the runtime component installs),
# icub_installable everything `cmake --install` installs.
add_custom_target(icub_programs)
add_custom_target(icub_installable)
add_dependencies(icub_installable icub_programs)

# Installs and exports a library of icub_add_library() as icub::<name without icub_>.
function(icub_install_library name)
  string(REGEX REPLACE "^icub_" "" _export_name "${name}")
  set_target_properties(${name} PROPERTIES EXPORT_NAME ${_export_name})
  add_library(icub::${_export_name} ALIAS ${name})
  get_target_property(_type ${name} TYPE)
  if(NOT _type STREQUAL "INTERFACE_LIBRARY")
    add_dependencies(icub_installable ${name})
  endif()
  install(TARGETS ${name} EXPORT ${ICUB_PACKAGE_NAME}_targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development)
endfunction()

# icub_install_program(target): a program, built into <build>/bin and installed into <prefix>/bin.
function(icub_install_program name)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  add_dependencies(icub_programs ${name})
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
endfunction()

# icub_install_headers([EXCLUDE pattern...]): the current folder's *.hpp, subfolders included,
# under <prefix>/include/icub/<the folder's path in the repository>.
function(icub_install_headers)
  cmake_parse_arguments(ARG "" "" "EXCLUDE" ${ARGN})
  file(RELATIVE_PATH _rel "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}")
  set(_excludes)
  foreach(_pattern IN LISTS ARG_EXCLUDE)
    list(APPEND _excludes PATTERN "${_pattern}" EXCLUDE)
  endforeach()
  install(DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/" DESTINATION "${ICUB_INSTALL_INCLUDEDIR}/${_rel}"
          COMPONENT development FILES_MATCHING PATTERN "*.hpp" ${_excludes})
endfunction()

# icub_install_data(folder... [PATTERN glob]): folders of the repository (relative to its root),
# kept as they are under <prefix>/share/icub_push_recovery/.
function(icub_install_data)
  cmake_parse_arguments(ARG "" "PATTERN" "" ${ARGN})
  foreach(_dir IN LISTS ARG_UNPARSED_ARGUMENTS)
    get_filename_component(_parent "${_dir}" DIRECTORY)
    install(DIRECTORY "${PROJECT_SOURCE_DIR}/${_dir}" DESTINATION "${ICUB_INSTALL_DATADIR}/${_parent}"
            COMPONENT runtime FILES_MATCHING PATTERN "${ARG_PATTERN}" PATTERN "__pycache__" EXCLUDE)
  endforeach()
endfunction()

# The control PC's units with the paths of the prefix given at install time (cmake --install
# --prefix; toolchain/systemd/configure_units.cmake), written straight into the destination so that
# an install as root leaves nothing in the build tree; and can-up.sh.
function(icub_install_units)
  if(IS_ABSOLUTE "${ICUB_INSTALL_SYSTEMD_UNITDIR}")
    set(_dest "\$ENV{DESTDIR}${ICUB_INSTALL_SYSTEMD_UNITDIR}")
  else()
    set(_dest "\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${ICUB_INSTALL_SYSTEMD_UNITDIR}")
  endif()
  install(CODE "block()
    set(PREFIX \"\${CMAKE_INSTALL_PREFIX}\")
    set(BINDIR \"${CMAKE_INSTALL_BINDIR}\")
    set(HELPERDIR \"${ICUB_INSTALL_HELPERDIR}\")
    set(DOCDIR \"${CMAKE_INSTALL_DOCDIR}\")
    set(OUT \"${_dest}\")
    include(\"${PROJECT_SOURCE_DIR}/toolchain/systemd/configure_units.cmake\")
    foreach(unit IN LISTS ICUB_UNITS)
      message(STATUS \"Installing: \${OUT}/\${unit}\")
      list(APPEND CMAKE_INSTALL_MANIFEST_FILES \"\${OUT}/\${unit}\")
    endforeach()
    set(CMAKE_INSTALL_MANIFEST_FILES \"\${CMAKE_INSTALL_MANIFEST_FILES}\" PARENT_SCOPE)
    endblock()"
    COMPONENT runtime)
  install(PROGRAMS "${PROJECT_SOURCE_DIR}/toolchain/can-up.sh" DESTINATION "${ICUB_INSTALL_HELPERDIR}"
          COMPONENT runtime)
endfunction()

# The generated version header: icub_version.hpp in both trees (the build tree's generated/,
# <prefix>/include/icub/), target icub::version. The git description is read at configure time.
function(icub_add_version_header)
  set(ICUB_GIT_DESCRIBE "")
  find_package(Git QUIET)
  if(GIT_FOUND AND EXISTS "${PROJECT_SOURCE_DIR}/.git")
    execute_process(COMMAND "${GIT_EXECUTABLE}" describe --always --dirty --tags
                    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}" OUTPUT_VARIABLE ICUB_GIT_DESCRIBE
                    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _rc)
    if(NOT _rc EQUAL 0)
      set(ICUB_GIT_DESCRIBE "")
    endif()
  endif()
  set(_dir "${PROJECT_BINARY_DIR}/generated")
  configure_file("${PROJECT_SOURCE_DIR}/toolchain/cmake/icub_version.hpp.in"
                 "${_dir}/icub_version.hpp" @ONLY)
  add_library(icub_version INTERFACE)
  target_include_directories(icub_version INTERFACE $<BUILD_INTERFACE:${_dir}>
                                                    $<INSTALL_INTERFACE:${ICUB_INSTALL_INCLUDEDIR}>)
  set_target_properties(icub_version PROPERTIES EXPORT_NAME version)
  add_library(icub::version ALIAS icub_version)
  install(TARGETS icub_version EXPORT ${ICUB_PACKAGE_NAME}_targets COMPONENT development)
  install(FILES "${_dir}/icub_version.hpp" DESTINATION "${ICUB_INSTALL_INCLUDEDIR}"
          COMPONENT development)
endfunction()

# The package: targets, config (the dependencies the exported targets name), version file. Called
# once every target exists.
function(icub_install_package)
  include(CMakePackageConfigHelpers)
  set(ICUB_PACKAGE_DEPENDENCIES "find_dependency(Eigen3 3.4 NO_MODULE)")
  if(TARGET icub_config_yaml)
    string(APPEND ICUB_PACKAGE_DEPENDENCIES "\nfind_dependency(yaml-cpp)")
  endif()
  if(TARGET icub_hil_runtime)
    string(APPEND ICUB_PACKAGE_DEPENDENCIES "\nfind_dependency(Threads)")
  endif()
  if(TARGET icub_json_report)
    string(APPEND ICUB_PACKAGE_DEPENDENCIES "\nfind_dependency(nlohmann_json 3)")
  endif()
  install(EXPORT ${ICUB_PACKAGE_NAME}_targets NAMESPACE icub::
          FILE ${ICUB_PACKAGE_NAME}Targets.cmake DESTINATION "${ICUB_INSTALL_CMAKEDIR}"
          COMPONENT development)
  configure_package_config_file(
    "${PROJECT_SOURCE_DIR}/toolchain/cmake/${ICUB_PACKAGE_NAME}Config.cmake.in"
    "${PROJECT_BINARY_DIR}/${ICUB_PACKAGE_NAME}Config.cmake"
    INSTALL_DESTINATION "${ICUB_INSTALL_CMAKEDIR}")
  # 0.y releases may break the interface at every minor version.
  write_basic_package_version_file("${PROJECT_BINARY_DIR}/${ICUB_PACKAGE_NAME}ConfigVersion.cmake"
                                   VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES "${PROJECT_BINARY_DIR}/${ICUB_PACKAGE_NAME}Config.cmake"
                "${PROJECT_BINARY_DIR}/${ICUB_PACKAGE_NAME}ConfigVersion.cmake"
          DESTINATION "${ICUB_INSTALL_CMAKEDIR}" COMPONENT development)
endfunction()
