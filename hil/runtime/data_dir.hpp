// Where the programs find their data files (the plot tools, the fault and experiment scenarios,
// the simulator's scenarios, the topologies), laid out as the repository's folders
// (hil/plots/, hil/experiments/faults/, ...). Looked up at run time, never compiled in:
//   1. $ICUB_DATA_DIR, when set and not empty;
//   2. installed: <the program's directory>/../share/icub_push_recovery (the install layout of
//      toolchain/cmake/IcubInstall.cmake, from /proc/self/exe);
//   3. built: the source tree named by icub_data_dir.txt, the marker CMake writes at the top of
//      the build tree, searched from the program's directory upwards.
// Configure time: allocates and throws.
#pragma once

#include <filesystem>
#include <string_view>

namespace icub::hil {

// The data directory; throws std::runtime_error saying where it looked.
std::filesystem::path data_dir();

// data_dir() / relative, which must exist (std::runtime_error naming both otherwise).
std::filesystem::path data_path(std::string_view relative);

}  // namespace icub::hil
