# A program built on the installed package alone (tests/install/CMakeLists.txt builds it against
# a temporary prefix): the controller on the installed model, one tick.
cmake_minimum_required(VERSION 3.25)
project(icub_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(icub_push_recovery 0.1 CONFIG REQUIRED)

add_executable(one_tick one_tick.cpp)
target_link_libraries(one_tick PRIVATE icub::control icub::version)
