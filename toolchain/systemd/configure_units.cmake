# Writes the systemd units for an install prefix: icub-*.service.in -> OUT/icub-*.service, with
# the absolute paths of the program, can-up.sh and the documentation under PREFIX; ICUB_UNITS
# names them. Variables:
# PREFIX (absolute), BINDIR, HELPERDIR, DOCDIR (relative to PREFIX, or absolute), OUT.
# Run at install time (IcubInstall.cmake, with the prefix the install is given) and at configure
# time for the tests (prefix /usr/local).
foreach(_var BINDIR HELPERDIR DOCDIR)
  if(IS_ABSOLUTE "${${_var}}")
    set(ICUB_UNIT_${_var} "${${_var}}")
  else()
    set(ICUB_UNIT_${_var} "${PREFIX}/${${_var}}")
  endif()
endforeach()
set(ICUB_UNITS icub-can-interfaces.service icub-can-up.service icub-controller.service)
foreach(_unit IN LISTS ICUB_UNITS)
  configure_file("${CMAKE_CURRENT_LIST_DIR}/${_unit}.in" "${OUT}/${_unit}" @ONLY)
endforeach()
