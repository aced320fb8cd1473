// A fake sysfs tree in a temporary directory for the pre-flight tests (hil/runtime/preflight.hpp
// reads <root>/sys/...).
#pragma once

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>

namespace icub::hil::testing {

class FakeSysfs {
 public:
  // The root is unique to the process and the test: ctest runs tests in parallel, and other
  // builds on the machine share TempDir().
  explicit FakeSysfs(const std::string& name)
      : root_(std::filesystem::path(::testing::TempDir()) /
              ("fake_root_" + name + "_" + std::to_string(::getpid()) + "_" + test_name())) {
    std::filesystem::remove_all(root_);
    std::filesystem::create_directories(root_ / "sys/class/net");
  }
  ~FakeSysfs() {
    std::error_code ec;
    std::filesystem::remove_all(root_, ec);
  }
  std::string root() const { return root_.string(); }

  static std::string test_name() {
    const ::testing::TestInfo* t = ::testing::UnitTest::GetInstance()->current_test_info();
    return t != nullptr ? t->name() : "none";
  }

  // A network interface: link type (280 CAN, 1 Ethernet), flags (bit 0 IFF_UP), operstate,
  // tx_queue_len; device: a real controller (sysfs has a device link), else virtual.
  void add_interface(const std::string& name, int type, unsigned flags,
                     const std::string& operstate, int txqueuelen, bool device = false) const {
    const std::filesystem::path d = root_ / "sys/class/net" / name;
    std::filesystem::create_directories(d);
    write(d / "type", std::to_string(type));
    char hex[16];
    std::snprintf(hex, sizeof hex, "0x%x", flags);
    write(d / "flags", hex);
    write(d / "operstate", operstate);
    write(d / "tx_queue_len", std::to_string(txqueuelen));
    if (device) std::filesystem::create_directories(d / "device");
  }
  // A vcan interface that is up (flags IFF_UP | IFF_RUNNING | IFF_NOARP, operstate unknown).
  void add_vcan(const std::string& name, int txqueuelen = 1000) const {
    add_interface(name, 280, 0xc1, "unknown", txqueuelen);
  }
  void write_file(const std::string& relative, const std::string& text) const {
    const std::filesystem::path p = root_ / relative;
    std::filesystem::create_directories(p.parent_path());
    write(p, text);
  }

 private:
  static void write(const std::filesystem::path& p, const std::string& text) {
    std::ofstream(p) << text << "\n";
  }
  std::filesystem::path root_;
};

}  // namespace icub::hil::testing
