# The steps of tests/install (cmake -P, STEP=install|consumer|program|cleanup): WORK holds the
# prefix (WORK/prefix), the consumer's build and the program's working directory.
set(PREFIX "${WORK}/prefix")
unset(ENV{ICUB_DATA_DIR})  # the installed program must find its data by itself

function(run)
  cmake_parse_arguments(ARG "" "DIR;OUT" "COMMAND" ${ARGN})
  if(NOT ARG_DIR)
    set(ARG_DIR "${WORK}")
  endif()
  execute_process(COMMAND ${ARG_COMMAND} WORKING_DIRECTORY "${ARG_DIR}" RESULT_VARIABLE rc
                  OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    list(JOIN ARG_COMMAND " " cmd)
    message(FATAL_ERROR "${cmd} (in ${ARG_DIR}): exit ${rc}\n${out}\n${err}")
  endif()
  if(ARG_OUT)
    set(${ARG_OUT} "${out}${err}" PARENT_SCOPE)
  endif()
endfunction()

# expect(<if() arguments as a list> message): FATAL_ERROR with message unless the condition holds.
function(expect condition message)
  if(NOT (${condition}))
    message(FATAL_ERROR "${message}")
  endif()
endfunction()

if(STEP STREQUAL "install")
  file(REMOVE_RECURSE "${WORK}")
  file(MAKE_DIRECTORY "${WORK}")
  foreach(program icub-sil icub-controller)
    if(NOT EXISTS "${BUILD_DIR}/bin/${program}")
      message(FATAL_ERROR "${BUILD_DIR}/bin/${program} is not built: build the tree first "
                          "(cmake --build ${BUILD_DIR} --target icub_installable)")
    endif()
  endforeach()
  run(COMMAND "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${PREFIX}" OUT log)
  # What must not be installed: tests, their support, the model generator.
  foreach(p include/icub/tests include/icub/model/gen lib/libicub_test_support.a
            bin/icub-model-gen share/icub_push_recovery/tests)
    expect("NOT;EXISTS;${PREFIX}/${p}" "${PREFIX}/${p}: installed, but it is not part of the package")
  endforeach()
  foreach(p include/icub/control/controller.hpp include/icub/model/generated/icub_model_data.hpp
            include/icub/icub_version.hpp include/icub/hil/runtime/data_dir.hpp
            lib/cmake/icub_push_recovery/icub_push_recoveryConfig.cmake
            lib/cmake/icub_push_recovery/icub_push_recoveryConfigVersion.cmake
            lib/systemd/system/icub-controller.service lib/systemd/system/icub-can-up.service
            lib/systemd/system/icub-can-interfaces.service libexec/icub_push_recovery/can-up.sh
            share/icub_push_recovery/firmware_if/topologies/icub_1khz.yaml
            share/icub_push_recovery/hil/experiments/scenarios/paper_push_recovery.yaml
            share/icub_push_recovery/sim/scenarios/standing.yaml
            share/icub_push_recovery/hil/runtime/robot.yaml
            share/doc/icub_push_recovery/docs/DEPLOYMENT.md
            share/doc/icub_push_recovery/model/generated/README.md)
    expect("EXISTS;${PREFIX}/${p}" "${PREFIX}/${p}: not installed")
  endforeach()
  # The units run the installed programs.
  file(STRINGS "${PREFIX}/lib/systemd/system/icub-controller.service" exec REGEX "^ExecStart=")
  expect("exec;MATCHES; ${PREFIX}/bin/icub-controller run " "icub-controller.service: ${exec}")
  file(STRINGS "${PREFIX}/lib/systemd/system/icub-can-up.service" exec REGEX "^ExecStart=")
  expect("exec;STREQUAL;ExecStart=${PREFIX}/libexec/icub_push_recovery/can-up.sh --from /run/icub-can/interfaces"
         "icub-can-up.service: ${exec}")
  file(STRINGS "${PREFIX}/lib/systemd/system/icub-can-interfaces.service" exec REGEX "^ExecStart=")
  expect("exec;STREQUAL;ExecStart=${PREFIX}/libexec/icub_push_recovery/can-up.sh --write-list /run/icub-can/interfaces \${ICUB_TOPOLOGY}"
         "icub-can-interfaces.service: ${exec}")
  # The installed files name neither the source nor the build tree (binaries included).
  file(GLOB_RECURSE files "${PREFIX}/*")
  string(REGEX REPLACE "([][+.*()^$?|\\])" "\\\\\\1" source_re "${SOURCE_DIR}/")
  string(REGEX REPLACE "([][+.*()^$?|\\])" "\\\\\\1" build_re "${BUILD_DIR}/")
  foreach(f IN LISTS files)
    file(STRINGS "${f}" hits REGEX "${source_re}|${build_re}")
    list(LENGTH hits n)
    expect("n;EQUAL;0" "${f}: names the source or build tree: ${hits}")
  endforeach()
elseif(STEP STREQUAL "consumer")
  set(dir "${WORK}/consumer")
  file(REMOVE_RECURSE "${dir}")
  run(COMMAND "${CMAKE_COMMAND}" -S "${SOURCE_DIR}/tests/install/consumer" -B "${dir}"
              -G "${GENERATOR}" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=${CXX}
              -DCMAKE_PREFIX_PATH=${PREFIX} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
  run(COMMAND "${CMAKE_COMMAND}" --build "${dir}")
  run(COMMAND "${dir}/one_tick" OUT out)
  message(STATUS "${out}")
  expect("out;MATCHES;^icub_push_recovery ${VERSION}: 23 joints, phase [0-9]+, faults 0x0, 0 torques bad"
         "one_tick: unexpected output: ${out}")
elseif(STEP STREQUAL "program")
  set(sil "${PREFIX}/bin/icub-sil")
  set(run_dir "${WORK}/run")
  file(REMOVE_RECURSE "${run_dir}")
  file(MAKE_DIRECTORY "${run_dir}")
  string(REPLACE "." "\\." version_re "${VERSION}")

  run(COMMAND "${sil}" --version DIR "${run_dir}" OUT out)
  expect("out;MATCHES;^icub-sil ${version_re}( \\([^)/]+\\))?\n$" "icub-sil --version: '${out}'")
  run(COMMAND "${PREFIX}/bin/icub-controller" --version DIR "${run_dir}" OUT out)
  expect("out;MATCHES;^icub-controller ${version_re}( \\([^)/]+\\))?\n$"
         "icub-controller --version: '${out}'")

  # The installed robot configuration reads back as the defaults print-config writes.
  run(COMMAND "${PREFIX}/bin/icub-controller" print-config --config
              "${PREFIX}/share/icub_push_recovery/hil/runtime/robot.yaml" DIR "${run_dir}" OUT from_file)
  run(COMMAND "${PREFIX}/bin/icub-controller" print-config DIR "${run_dir}" OUT defaults)
  string(REGEX REPLACE "^#[^\n]*\n" "" from_file "${from_file}")
  string(REGEX REPLACE "^#[^\n]*\n" "" defaults "${defaults}")
  if(NOT from_file STREQUAL defaults)  # by name: the YAML's comments hold semicolons
    message(FATAL_ERROR "the installed robot.yaml is not the defaults print-config writes")
  endif()

  # The shipped fault scenarios, read from the prefix.
  run(COMMAND "${sil}" faults --list DIR "${run_dir}" OUT out)
  file(GLOB shipped RELATIVE "${SOURCE_DIR}/hil/experiments/faults"
       "${SOURCE_DIR}/hil/experiments/faults/*.yaml")
  list(LENGTH shipped n_shipped)
  expect("n_shipped;GREATER;0" "no fault scenarios in the source tree")
  string(REGEX MATCHALL "[^\n]+" lines "${out}")
  list(LENGTH lines n_lines)
  expect("n_lines;EQUAL;${n_shipped}" "faults --list: ${n_lines} lines for ${n_shipped} files:\n${out}")
  foreach(line IN LISTS lines)
    string(REGEX MATCH "[^ ]+$" path "${line}")
    get_filename_component(name "${path}" NAME)
    expect("path;STREQUAL;${PREFIX}/share/icub_push_recovery/hil/experiments/faults/${name}"
           "faults --list: '${line}' is not a file of the prefix")
  endforeach()

  # A plot tool of the prefix: the script runs (exit 0), and draws unless matplotlib is missing.
  run(COMMAND "${sil}" balance --duration 0.3 --plot "${run_dir}/balance.png" --quiet
      DIR "${run_dir}" OUT out)
  if(NOT out MATCHES "cannot import matplotlib")
    expect("EXISTS;${run_dir}/balance.png" "balance --plot wrote no PNG:\n${out}")
  endif()

  # An explicit data directory wins; a bad one is an error naming it.
  execute_process(COMMAND "${CMAKE_COMMAND}" -E env ICUB_DATA_DIR=${run_dir}/none "${sil}"
                          faults --list
                  WORKING_DIRECTORY "${run_dir}" RESULT_VARIABLE rc ERROR_VARIABLE err
                  OUTPUT_QUIET)
  expect("rc;EQUAL;2" "faults --list with a missing ICUB_DATA_DIR: exit ${rc}")
  expect("err;MATCHES;ICUB_DATA_DIR=${run_dir}/none: not a directory" "ICUB_DATA_DIR error: ${err}")
elseif(STEP STREQUAL "cleanup")
  file(REMOVE_RECURSE "${WORK}")
else()
  message(FATAL_ERROR "STEP: install, consumer, program or cleanup expected, not '${STEP}'")
endif()
