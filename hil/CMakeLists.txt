# hil/: executables and the real-time runner. Until the SIL exists [M6], icub-sil prints the model.
find_package(CLI11 CONFIG REQUIRED)
add_executable(icub-sil main.cpp model_summary.cpp)
target_link_libraries(icub-sil PRIVATE icub_model icub_control icub_sim icub_flags CLI11::CLI11)
