# model/: the generated fixed-size iCub model and its rigid-body algorithms (Eigen only).
if(ICUB_BUILD_GENERATOR)
  add_subdirectory(gen)
endif()

icub_add_library(icub_model
  SOURCES model.cpp kinematics.cpp jacobian.cpp centroidal.cpp crba.cpp rnea.cpp aba.cpp
          gravity_stiffness.cpp
  DEPS Eigen3::Eigen)

# A user URDF replaces the committed model: generate at build time into the build tree, whose
# include directory then comes first. Generator errors stop the build.
set(ICUB_MODEL_GEN_EXECUTABLE "" CACHE FILEPATH
    "A prebuilt icub-model-gen to use for ICUB_MODEL_URDF instead of building it")
if(ICUB_MODEL_URDF)
  if(ICUB_MODEL_GEN_EXECUTABLE)
    set(_gen "${ICUB_MODEL_GEN_EXECUTABLE}")
  elseif(ICUB_BUILD_GENERATOR)
    set(_gen icub-model-gen)
  else()
    message(FATAL_ERROR "ICUB_MODEL_URDF needs ICUB_BUILD_GENERATOR=ON (urdfdom on the host) "
                        "or ICUB_MODEL_GEN_EXECUTABLE")
  endif()
  if(NOT EXISTS "${ICUB_MODEL_URDF}")
    message(FATAL_ERROR "ICUB_MODEL_URDF: no such file: ${ICUB_MODEL_URDF}")
  endif()
  set(_gen_dir "${CMAKE_BINARY_DIR}/generated_model")
  set(_gen_header "${_gen_dir}/model/generated/icub_model_data.hpp")
  add_custom_command(
    OUTPUT "${_gen_header}" "${_gen_dir}/icub_reduced.urdf"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${_gen_dir}/model/generated"
    COMMAND ${_gen} --urdf "${ICUB_MODEL_URDF}" --header "${_gen_header}"
            --reduced-urdf "${_gen_dir}/icub_reduced.urdf"
    DEPENDS ${_gen} "${ICUB_MODEL_URDF}"
    COMMENT "Generating the model from ${ICUB_MODEL_URDF}"
    VERBATIM)
  add_custom_target(icub_model_generate DEPENDS "${_gen_header}")
  add_dependencies(icub_model icub_model_generate)
  target_include_directories(icub_model BEFORE PUBLIC $<BUILD_INTERFACE:${_gen_dir}>)
  set(ICUB_REDUCED_URDF "${_gen_dir}/icub_reduced.urdf" CACHE INTERNAL "")
  # The generated header replaces the committed one in the installed headers too.
  icub_install_headers(EXCLUDE gen icub_model_data.hpp)
  install(FILES "${_gen_header}" DESTINATION "${ICUB_INSTALL_INCLUDEDIR}/model/generated"
          COMPONENT development)
else()
  set(ICUB_REDUCED_URDF "${CMAKE_CURRENT_SOURCE_DIR}/generated/icub_reduced.urdf" CACHE INTERNAL "")
  icub_install_headers(EXCLUDE gen)
endif()
