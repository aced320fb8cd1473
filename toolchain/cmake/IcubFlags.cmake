# Compiler flags for the project's own targets. Third-party headers come in as SYSTEM includes,
# so -Werror applies to our code only.
include_guard(GLOBAL)

add_library(icub_flags INTERFACE)
target_compile_options(icub_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wnon-virtual-dtor
  -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion
  -Wimplicit-fallthrough)
if(ICUB_WERROR)
  target_compile_options(icub_flags INTERFACE -Werror)
endif()
# Deterministic floating point: no fast-math, no FMA contraction, so that every build of a given
# architecture gives the same bits.
target_compile_options(icub_flags INTERFACE -ffp-contract=off -fno-fast-math)
if(ICUB_SANITIZE)
  target_compile_options(icub_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                              -fno-sanitize-recover=all)
  target_link_options(icub_flags INTERFACE -fsanitize=address,undefined)
  target_compile_definitions(icub_flags INTERFACE ICUB_SANITIZED=1)
endif()
# Debug builds abort on any Eigen heap allocation inside regions that forbid it.
target_compile_definitions(icub_flags INTERFACE $<$<CONFIG:Debug>:EIGEN_RUNTIME_NO_MALLOC>)

# icub_add_library(name SOURCES ... DEPS ...): a project library with the flags above, installed
# and exported as icub::<name without its icub_ prefix> (toolchain/cmake/IcubInstall.cmake). Its
# headers are included from the source root in the build tree and from include/icub once
# installed, so that both read "control/controller.hpp".
function(icub_add_library name)
  cmake_parse_arguments(ARG "INTERFACE" "" "SOURCES;DEPS" ${ARGN})
  set(_includes $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${ICUB_INSTALL_INCLUDEDIR}>)
  if(ARG_INTERFACE)
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${_includes})
    target_link_libraries(${name} INTERFACE ${ARG_DEPS})
  else()
    add_library(${name} STATIC ${ARG_SOURCES})
    target_include_directories(${name} PUBLIC ${_includes})
    # The warning flags are the project's own business: not exported.
    target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE $<BUILD_INTERFACE:icub_flags>)
  endif()
  icub_install_library(${name})
endfunction()
