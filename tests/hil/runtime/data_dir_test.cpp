// hil/runtime/data_dir.hpp: the override, its error, the build tree's fallback to the source tree
// and data_path's error. The installed lookup (next to the program) is tests/install's.
#include "hil/runtime/data_dir.hpp"

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace icub::hil {
namespace {

namespace fs = std::filesystem;

// Sets ICUB_DATA_DIR for one test and restores what was there.
class DataDirEnv : public ::testing::Test {
 protected:
  DataDirEnv() {
    if (const char* v = std::getenv("ICUB_DATA_DIR")) {
      saved_ = v;
      had_ = true;
    }
    ::unsetenv("ICUB_DATA_DIR");
  }
  ~DataDirEnv() override {
    if (had_) {
      ::setenv("ICUB_DATA_DIR", saved_.c_str(), 1);
    } else {
      ::unsetenv("ICUB_DATA_DIR");
    }
  }
  std::string saved_;
  bool had_ = false;
};

std::string error_of(void (*f)()) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST_F(DataDirEnv, BuildTreeFindsTheSourceTree) {
  const fs::path dir = data_dir();
  EXPECT_TRUE(fs::equivalent(dir, ICUB_SOURCE_DIR)) << dir;
  EXPECT_TRUE(fs::is_regular_file(data_path("hil/plots/plot_common.py")));
  EXPECT_TRUE(fs::is_directory(data_path("hil/experiments/faults")));
}

TEST_F(DataDirEnv, OverrideWins) {
  const fs::path tmp = fs::path(::testing::TempDir()) / "icub_data_dir_override";
  fs::remove_all(tmp);
  fs::create_directories(tmp / "hil/plots");
  ::setenv("ICUB_DATA_DIR", tmp.c_str(), 1);
  EXPECT_EQ(data_dir(), tmp);
  EXPECT_EQ(data_path("hil/plots"), tmp / "hil/plots");
  const std::string e = error_of([] { data_path("hil/experiments/faults"); });
  EXPECT_NE(e.find((tmp / "hil/experiments/faults").string() + ": not found in the data directory"),
            std::string::npos)
      << e;
  fs::remove_all(tmp);
}

TEST_F(DataDirEnv, EmptyOverrideIsIgnoredAndABadOneNamed) {
  ::setenv("ICUB_DATA_DIR", "", 1);
  EXPECT_TRUE(fs::equivalent(data_dir(), ICUB_SOURCE_DIR));
  ::setenv("ICUB_DATA_DIR", "/nonexistent/icub-data", 1);
  EXPECT_EQ(error_of([] { data_dir(); }), "ICUB_DATA_DIR=/nonexistent/icub-data: not a directory");
}

}  // namespace
}  // namespace icub::hil
