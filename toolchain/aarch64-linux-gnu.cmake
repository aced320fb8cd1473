# Cross toolchain for 64-bit ARM Linux with Debian's g++-aarch64-linux-gnu.
#   cmake --preset aarch64            (or: cmake -DCMAKE_TOOLCHAIN_FILE=toolchain/aarch64-linux-gnu.cmake)
# Builds the embedded libraries (model/, control/); host tools are off when cross-compiling.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(ICUB_CROSS_TRIPLE aarch64-linux-gnu)
set(CMAKE_C_COMPILER ${ICUB_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${ICUB_CROSS_TRIPLE}-g++)
set(CMAKE_AR ${ICUB_CROSS_TRIPLE}-ar CACHE FILEPATH "Archiver")
set(CMAKE_RANLIB ${ICUB_CROSS_TRIPLE}-ranlib CACHE FILEPATH "Ranlib")
set(CMAKE_STRIP ${ICUB_CROSS_TRIPLE}-strip CACHE FILEPATH "Strip")

# Debian's cross compiler has its target headers and libraries in /usr/aarch64-linux-gnu (its
# sysroot is "/"). Search target libraries and headers there only, never the host's x86-64 ones;
# run host programs (python3, the code generator's interpreter, ...) from the host.
set(CMAKE_FIND_ROOT_PATH /usr/${ICUB_CROSS_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# Eigen is header-only and architecture-independent: the host's libeigen3-dev
# (/usr/include/eigen3, config in /usr/share/eigen3/cmake) is valid for the target too, and Debian
# has no separate arm64 package to install for the cross build. With package mode ONLY,
# find_package(Eigen3) would look under /usr/aarch64-linux-gnu and fail, so point it at the host's
# config file. Pinning this one package keeps every other package (compiled, so arch-specific)
# restricted to the target root, which a blanket CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH or adding
# / to CMAKE_FIND_ROOT_PATH would not.
if(NOT DEFINED Eigen3_DIR AND EXISTS /usr/share/eigen3/cmake/Eigen3Config.cmake)
  set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "Host Eigen3 config (header-only, arch-independent)")
endif()
