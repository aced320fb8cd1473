# The configuration readers under libFuzzer, ASan and UBSan (readers_fuzz.cpp): one build of
# the readers' sources with clang (fuzz.build_readers, both cores), then each reader for a
# bounded time from the repository's files and corpus/<reader>/ (fuzz.<reader>). Label fuzz;
# skipped without clang, libFuzzer or lld. Longer runs: readers_fuzz_test.sh run ... <seconds>.
find_program(ICUB_CLANGXX NAMES clang++-14 clang++)
if(ICUB_CLANGXX)
  set(ICUB_FUZZ_READER_SECONDS 8 CACHE STRING "Seconds each reader's fuzz test runs the fuzzer")
  set(_script ${CMAKE_CURRENT_SOURCE_DIR}/readers_fuzz_test.sh)
  set(_work ${CMAKE_CURRENT_BINARY_DIR}/readers)
  # What the readers use, as this build made it (the readers themselves are compiled again).
  add_test(NAME fuzz.build_readers
           COMMAND ${_script} build ${ICUB_CLANGXX} ${PROJECT_SOURCE_DIR} ${_work}
                   $<TARGET_FILE:icub_model> $<TARGET_FILE:icub_control>
                   $<TARGET_FILE:icub_hil_controller_node> $<TARGET_FILE:icub_firmware_if>
                   $<TARGET_FILE:icub_can_protocol>)
  set_tests_properties(fuzz.build_readers PROPERTIES LABELS "fuzz" SKIP_RETURN_CODE 77
                       FIXTURES_SETUP fuzz_readers PROCESSORS 2 TIMEOUT 600)
  foreach(reader experiment scenario topology fault config)
    add_test(NAME fuzz.${reader}
             COMMAND ${_script} run ${PROJECT_SOURCE_DIR} ${_work} ${reader}
                     ${ICUB_FUZZ_READER_SECONDS})
    set_tests_properties(fuzz.${reader} PROPERTIES LABELS "fuzz" SKIP_RETURN_CODE 77
                         FIXTURES_REQUIRED fuzz_readers TIMEOUT 300)
  endforeach()
endif()
