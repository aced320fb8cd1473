# The installed package (label install): `cmake --install` of this build tree into a temporary
# prefix outside the source and build trees, then a consumer project built on it alone
# (consumer/: find_package, the controller on the installed model, one tick), and the installed
# icub-sil run from a directory outside the trees: its --version, the shipped fault scenarios and
# a plot tool found under the prefix, no source or build path anywhere in the prefix. The install
# reuses what the build made (run after building everything, or the target icub_installable); it
# builds nothing of the project.
if(NOT TARGET icub-sil)
  return()
endif()
string(MD5 _tree "${PROJECT_BINARY_DIR}")
string(SUBSTRING "${_tree}" 0 12 _tree)
set(ICUB_INSTALL_TEST_DIR "/tmp/icub_push_recovery-install-${_tree}")

function(icub_install_test name step)
  add_test(NAME install.${name}
           COMMAND ${CMAKE_COMMAND} -DSTEP=${step} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                   -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK=${ICUB_INSTALL_TEST_DIR}
                   -DVERSION=${PROJECT_VERSION} -DCXX=${CMAKE_CXX_COMPILER}
                   "-DGENERATOR=${CMAKE_GENERATOR}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
  set_tests_properties(install.${name} PROPERTIES LABELS install ${ARGN})
endfunction()

icub_install_test(prefix install FIXTURES_SETUP icub_installed TIMEOUT 60)
icub_install_test(consumer consumer FIXTURES_REQUIRED icub_installed TIMEOUT 120)
icub_install_test(program program FIXTURES_REQUIRED icub_installed
                  TIMEOUT 60)
icub_install_test(cleanup cleanup FIXTURES_CLEANUP icub_installed)
