# Fails when a folder includes one it must not depend on, when model/ or control/ use
# dynamic-size Eigen types, or when firmware_if/ or sim/ carry simulated boards or fault injection
# (they live in hil/sil/). firmware_if/ may include the controller's two I/O contract headers
# (plain data: control/sensor_state.hpp, control/command.hpp) and the configuration field lists'
# vocabulary (control/config_fields.hpp, standard library only) and nothing else of control/; sim/
# may include the configuration files' YAML reader (firmware_if/yaml_reader.hpp) only.
set(rules
  "control:firmware_if|sim|hil|tests"
  "model:control|firmware_if|sim|hil|tests"
  "firmware_if:control|sim|hil|tests"
  "sim:control|firmware_if|hil|tests"
  "hil/runtime:sim|hil/sil|hil/experiments|hil/apps|tests")
set(errors "")
foreach(rule ${rules})
  string(REPLACE ":" ";" parts "${rule}")
  list(GET parts 0 folder)
  list(GET parts 1 forbidden)
  file(GLOB_RECURSE files "${SOURCE_DIR}/${folder}/*.hpp" "${SOURCE_DIR}/${folder}/*.cpp"
                          "${SOURCE_DIR}/${folder}/*.h")
  foreach(f ${files})
    file(STRINGS "${f}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"](${forbidden})/")
    foreach(l ${lines})
      if(folder STREQUAL "firmware_if" AND
         l MATCHES "control/(sensor_state|command|config_fields)\\.hpp")
        continue()
      endif()
      if(folder STREQUAL "sim" AND l MATCHES "firmware_if/yaml_reader\\.hpp")
        continue()
      endif()
      string(APPEND errors "${f}: '${l}': ${folder}/ must not include (${forbidden})/\n")
    endforeach()
    if(folder STREQUAL "model" OR folder STREQUAL "control")
      file(STRINGS "${f}" dyn REGEX "Eigen::Dynamic|MatrixX[dfi]|VectorX[dfi]")
      foreach(l ${dyn})
        string(APPEND errors "${f}: '${l}': no dynamic-size Eigen types in ${folder}/\n")
      endforeach()
    endif()
  endforeach()
endforeach()
# What runs only in simulation stays out of the folders the robot's program is built from.
foreach(folder firmware_if sim)
  file(GLOB_RECURSE files "${SOURCE_DIR}/${folder}/*.hpp" "${SOURCE_DIR}/${folder}/*.cpp")
  foreach(f ${files})
    file(STRINGS "${f}" lines REGEX "^[ \t]*(class|struct)[ \t]+(Virtual[A-Za-z]*Board[A-Za-z]*|FaultInjecting[A-Za-z]*|BabblingNode)[ \t{:]")
    foreach(l ${lines})
      string(APPEND errors "${f}: '${l}': simulated boards and fault injection belong in hil/sil/\n")
    endforeach()
  endforeach()
endforeach()
# SocketCAN's kernel headers stay in one file (docs/design.md, CAN), plus the rtnetlink query of
# a CAN interface's bit timing (<linux/can/netlink.h> only, for the pre-flight checks).
set(all_sources "")
foreach(dir model control firmware_if sim hil tests)
  file(GLOB_RECURSE found "${SOURCE_DIR}/${dir}/*.hpp" "${SOURCE_DIR}/${dir}/*.cpp" "${SOURCE_DIR}/${dir}/*.h")
  list(APPEND all_sources ${found})
endforeach()
foreach(f ${all_sources})
  if(f STREQUAL "${SOURCE_DIR}/firmware_if/socketcan.cpp")
    continue()
  endif()
  file(STRINGS "${f}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*<linux/can")
  foreach(l ${lines})
    if(f STREQUAL "${SOURCE_DIR}/firmware_if/can_netlink.cpp" AND l MATCHES "<linux/can/netlink\\.h>")
      continue()
    endif()
    string(APPEND errors "${f}: '${l}': only firmware_if/socketcan.cpp includes <linux/can*.h> "
                         "(and firmware_if/can_netlink.cpp <linux/can/netlink.h>)\n")
  endforeach()
endforeach()
if(errors)
  message(FATAL_ERROR "Layering violations:\n${errors}")
endif()
message(STATUS "layering: model/, control/, firmware_if/, sim/ and hil/runtime/ include only what they may")
