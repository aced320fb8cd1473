# hil.tick_instructions: runs tick_instructions under callgrind, counting only inside
# ControllerNode::cycle (the host cycle: read + update + write) while the program has
# instrumentation on (N swing ticks), and fails when the instructions per tick exceed BUDGET.
#   cmake -DVALGRIND=... -DEXE=... -DTICKS=N -DBUDGET=Ir -DOUT=callgrind.out -P tick_instructions.cmake
foreach(v VALGRIND EXE TICKS BUDGET OUT)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "tick_instructions.cmake: -D${v}=... is required")
  endif()
endforeach()
file(REMOVE "${OUT}")
execute_process(
  COMMAND "${VALGRIND}" --tool=callgrind --instr-atstart=no
          "--toggle-collect=*ControllerNode::cycle*" "--callgrind-out-file=${OUT}"
          "${EXE}" "${TICKS}"
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "tick_instructions under callgrind failed (${rc}):\n${err}")
endif()
file(STRINGS "${OUT}" totals REGEX "^totals: [0-9]+")
if(NOT totals)
  message(FATAL_ERROR "no totals in ${OUT}:\n${err}")
endif()
list(GET totals 0 line)
string(REGEX REPLACE "^[a-z]+: ([0-9]+).*" "\\1" ir "${line}")
math(EXPR per_tick "${ir} / ${TICKS}")
math(EXPR percent "100 * ${per_tick} / ${BUDGET}")
message("host cycle in the swing: ${per_tick} instructions per tick (${ir} over ${TICKS} ticks); "
        "budget ${BUDGET} (${percent}% used)")
if(per_tick GREATER BUDGET)
  message(FATAL_ERROR "host cycle: ${per_tick} instructions per tick exceed the budget ${BUDGET} "
                      "(tests/hil/CMakeLists.txt: ICUB_TICK_INSTRUCTIONS_BUDGET)")
endif()
