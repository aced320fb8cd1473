# The robot's program carries no simulation: no symbol of the simulator, the simulated boards,
# the fault injection or the experiments is defined in icub-controller (while the controller's
# own are, so the check cannot pass on an empty list), and its help offers no simulation option.
# -DNM=... -DEXE=...
execute_process(COMMAND ${NM} -C --defined-only ${EXE} OUTPUT_VARIABLE symbols
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${NM} ${EXE} failed (${rc})")
endif()
string(REGEX MATCH "icub::control::Controller::update\\(" controller "${symbols}")
if(NOT controller)
  message(FATAL_ERROR "${EXE} defines no icub::control::Controller::update: the check would "
                      "prove nothing")
endif()
set(forbidden
  "icub::sim::"
  "icub::hil::(PlantNode|CanLoop|InProcessLoop|PlantJudge)"
  "icub::hil::Virtual(Joint|Sensor)Board"
  "icub::hil::VirtualBoardSet"
  "icub::hil::(FaultInjectingTransport|BabblingNode|FaultInjector)"
  "icub::hil::(load_fault_scenario|FaultScenario)"
  "icub::hil::(load_push_experiment|PushExperiment|run_push_experiment)"
  "icub::hil::sil_")
set(errors "")
foreach(pattern ${forbidden})
  string(REGEX MATCHALL "[^\n]*${pattern}[^\n]*" found "${symbols}")
  list(LENGTH found n)
  if(n GREATER 0)
    list(GET found 0 first)
    string(APPEND errors "  ${n} symbol(s) matching '${pattern}', e.g. ${first}\n")
  endif()
endforeach()
if(errors)
  message(FATAL_ERROR "${EXE} links simulation code:\n${errors}")
endif()
# Every subcommand's help: nothing about a plant, a simulator, experiments, pushes or faults.
foreach(sub "" run preflight interfaces bus-load print-config)
  if(sub STREQUAL "")
    execute_process(COMMAND ${EXE} --help OUTPUT_VARIABLE help RESULT_VARIABLE rc)
  else()
    execute_process(COMMAND ${EXE} ${sub} --help OUTPUT_VARIABLE help RESULT_VARIABLE rc)
  endif()
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${EXE} ${sub} --help failed (${rc})")
  endif()
  string(TOLOWER "${help}" help)
  string(REGEX MATCH "(simulat|plant|experiment|--push|impulse|inject|scenario| sil[ -])" bad "${help}")
  if(bad)
    message(FATAL_ERROR "`icub-controller ${sub} --help` mentions '${bad}':\n${help}")
  endif()
endforeach()
message(STATUS "icub-controller: no simulation symbol, no simulation option")
