# Fails when a folder includes one it must not depend on, or when model/ or control/ use
# dynamic-size Eigen types. firmware_if/ may include the controller's two I/O contract headers
# (plain data: control/sensor_state.hpp, control/command.hpp) and nothing else of control/.
set(rules
  "control:firmware_if|sim|hil|tests"
  "model:control|firmware_if|sim|hil|tests"
  "firmware_if:control|sim|hil|tests"
  "sim:control|hil|tests")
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
      if(folder STREQUAL "firmware_if" AND l MATCHES "control/(sensor_state|command)\\.hpp")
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
if(errors)
  message(FATAL_ERROR "Layering violations:\n${errors}")
endif()
message(STATUS "layering: model/, control/, firmware_if/ and sim/ respect DESIGN.md section 2")
