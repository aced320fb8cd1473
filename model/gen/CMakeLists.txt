# icub-model-gen: the build-time URDF-to-C++ model generator (host tool; needs urdfdom, CLI11 and
# libcrypto for the source file's SHA-256).
find_package(urdfdom REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)

add_executable(icub-model-gen
  generate_model.cpp
  reduce_tree.cpp
  sha256.cpp
  text_output.cpp
  write_header.cpp
  write_urdf.cpp)
# Sources include "model/gen/..." from the project root (two levels up from here).
target_include_directories(icub-model-gen PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/../..")
target_compile_features(icub-model-gen PRIVATE cxx_std_20)
target_link_libraries(icub-model-gen PRIVATE urdfdom::urdfdom_model CLI11::CLI11 OpenSSL::Crypto
                                             icub_flags)
