icub_add_test(model_facts_test SOURCES model_facts_test.cpp LABELS unit)
# Not under the sanitizers (46 s of their compile): the algorithms it checks run sanitised in the
# controller's and the simulator's unit tests; it runs in the release stage.
if(NOT ICUB_SANITIZE)
  icub_add_test(dynamics_consistency_test SOURCES dynamics_consistency_test.cpp LABELS unit)
endif()
icub_add_test(allocation_test SOURCES allocation_test.cpp LABELS unit)
icub_add_test(torque_limits_test SOURCES torque_limits_test.cpp LABELS unit)
icub_add_test(gravity_stiffness_test SOURCES gravity_stiffness_test.cpp LABELS unit)
if(ICUB_ORACLES)
  add_subdirectory(oracle)
endif()

# The generator: regeneration reproduces the committed model; bad inputs stop it clearly.
if(TARGET icub-model-gen)
  add_test(NAME model.regeneration
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/regeneration_test.sh $<TARGET_FILE:icub-model-gen>
                   ${ICUB_REFERENCE_DIR} ${PROJECT_SOURCE_DIR}/model/generated)
  set_tests_properties(model.regeneration PROPERTIES LABELS "regen" SKIP_RETURN_CODE 77)
  add_test(NAME model.generator_errors
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/generator_errors_test.sh $<TARGET_FILE:icub-model-gen>)
  set_tests_properties(model.generator_errors PROPERTIES LABELS "regen")
  add_test(NAME model.build_option
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/build_option_test.sh ${PROJECT_SOURCE_DIR}
                   ${ICUB_REFERENCE_DIR} $<TARGET_FILE:icub-model-gen>)
  set_tests_properties(model.build_option PROPERTIES LABELS "regen" SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()
