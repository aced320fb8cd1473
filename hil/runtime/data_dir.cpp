#include "hil/runtime/data_dir.hpp"

#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>

namespace icub::hil {

namespace fs = std::filesystem;

namespace {

#ifndef ICUB_DATADIR_FROM_BINDIR
#define ICUB_DATADIR_FROM_BINDIR "../share/icub_push_recovery"
#endif
constexpr const char* kBuildTreeMarker = "icub_data_dir.txt";

fs::path program_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  return exe.parent_path();
}

// The source tree named by the build tree's marker, searched from dir upwards; empty if none.
fs::path build_tree_data_dir(fs::path dir) {
  std::error_code ec;
  while (!dir.empty()) {
    const fs::path marker = dir / kBuildTreeMarker;
    if (fs::is_regular_file(marker, ec)) {
      std::ifstream in(marker);
      std::string line;
      std::getline(in, line);
      if (!line.empty() && fs::is_directory(line, ec)) return line;
    }
    if (dir == dir.root_path()) break;
    dir = dir.parent_path();
  }
  return {};
}

}  // namespace

fs::path data_dir() {
  std::error_code ec;
  if (const char* env = std::getenv("ICUB_DATA_DIR"); env != nullptr && *env != '\0') {
    if (!fs::is_directory(env, ec)) {
      throw std::runtime_error(std::string("ICUB_DATA_DIR=") + env + ": not a directory");
    }
    return env;
  }
  const fs::path bin = program_dir();
  if (bin.empty()) {
    throw std::runtime_error("cannot read /proc/self/exe to find the data directory");
  }
  const fs::path installed = (bin / ICUB_DATADIR_FROM_BINDIR).lexically_normal();
  if (fs::is_directory(installed, ec)) return installed;
  if (fs::path built = build_tree_data_dir(bin); !built.empty()) return built;
  throw std::runtime_error("no data directory: neither " + installed.string() +
                           " (installed) nor a build tree's " + kBuildTreeMarker + " above " +
                           bin.string() + "; set ICUB_DATA_DIR");
}

fs::path data_path(std::string_view relative) {
  const fs::path dir = data_dir();
  const fs::path p = dir / relative;
  std::error_code ec;
  if (!fs::exists(p, ec)) {
    throw std::runtime_error(p.string() + ": not found in the data directory " + dir.string());
  }
  return p;
}

}  // namespace icub::hil
