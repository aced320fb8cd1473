// `icub-controller preflight` and `icub-controller interfaces` (hil/apps/preflight_command.hpp) on
// a fake sysfs tree: the table, the exit codes (0 ready, 1 an error, 2 a bad topology file), the
// interface lines.
#include "hil/apps/preflight_command.hpp"

#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "firmware_if/topology.hpp"
#include "tests/hil/runtime/fake_sysfs.hpp"

namespace icub::hil {
namespace {

using testing::FakeSysfs;

struct CommandRun {
  int code;
  std::string out, err;
};

PreflightCommandOptions ready_options(const FakeSysfs& fs) {
  PreflightCommandOptions o;
  o.checks.root = fs.root();
  o.checks.query_link = [](const std::string&) {
    firmware_if::CanLinkInfo l;
    l.exists = true;
    l.kind = "vcan";
    return l;
  };
  o.credentials = [] {
    ProcessCredentials c;
    c.euid = 998;
    c.effective_caps = (std::uint64_t{1} << kCapSysNice) | (std::uint64_t{1} << kCapIpcLock);
    return c;
  };
  o.host = false;
  return o;
}

CommandRun preflight(const PreflightCommandOptions& o) {
  std::ostringstream out, err;
  const int code = run_preflight(o, out, err);
  return {code, out.str(), err.str()};
}

void add_default_buses(const FakeSysfs& fs) {
  for (const firmware_if::BusConfig& b : firmware_if::default_topology().buses)
    fs.add_vcan(b.interface);
}

TEST(PreflightCommand, ReadyExitsZeroWithATable) {
  FakeSysfs fs("cmd_ready");
  add_default_buses(fs);
  const CommandRun r = preflight(ready_options(fs));
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("bus               interface  check        result"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("left_hip          can3       bitrate      info     virtual CAN (vcan): "
                       "bitrate not applicable"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("-                 -          user         ok       uid 998"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("firmware_if::RobotInterface::startup_step"), std::string::npos);
  EXPECT_NE(r.out.find("pre-flight: 0 error(s), 0 warning(s): ready"), std::string::npos) << r.out;
}

TEST(PreflightCommand, AMissingInterfaceExitsOne) {
  FakeSysfs fs("cmd_missing");
  add_default_buses(fs);
  std::filesystem::remove_all(std::filesystem::path(fs.root()) / "sys/class/net/can7");
  const CommandRun r = preflight(ready_options(fs));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("ERROR    can7 (bus feet_ft) does not exist"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 error(s), 0 warning(s): NOT READY"), std::string::npos) << r.out;
}

TEST(PreflightCommand, RootExitsOneUnlessAllowed) {
  FakeSysfs fs("cmd_root");
  add_default_buses(fs);
  PreflightCommandOptions o = ready_options(fs);
  o.credentials = [] { return ProcessCredentials{}; };  // euid 0, no capabilities, no limits
  CommandRun r = preflight(o);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("running as root is refused"), std::string::npos) << r.out;
  o.privilege_options.allow_root = true;
  r = preflight(o);
  EXPECT_EQ(r.code, 0) << r.out;
  o.privileges = false;
  o.privilege_options.allow_root = false;
  r = preflight(o);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.find(" user "), std::string::npos) << r.out;
}

TEST(PreflightCommand, ABadTopologyExitsTwoNamingTheFile) {
  const std::string path = ::testing::TempDir() + "preflight_bad_topology.yaml";
  std::ofstream(path) << "control_rate_hz: 1000\nbuses:\n  - name: torso\n    interface: can0\n"
                         "    bitrate_bps: fast\n";
  PreflightCommandOptions o;
  o.topology_path = path;
  const CommandRun r = preflight(o);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("icub-controller preflight: error: " + path + ":5"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("bitrate_bps"), std::string::npos) << r.err;

  std::ostringstream out, err;
  EXPECT_EQ(run_interfaces({path}, out, err), 2);
  EXPECT_NE(err.str().find("icub-controller interfaces: error: " + path + ":5"), std::string::npos)
      << err.str();
  EXPECT_EQ(out.str(), "");
}

TEST(InterfacesCommand, OneLinePerBus) {
  std::ostringstream out, err;
  EXPECT_EQ(run_interfaces({}, out, err), 0) << err.str();
  EXPECT_EQ(out.str(),
            "can0 1000000\ncan1 1000000\ncan2 1000000\ncan3 1000000\ncan4 1000000\n"
            "can5 1000000\ncan6 1000000\ncan7 1000000\ncan8 1000000\n");
}

}  // namespace
}  // namespace icub::hil
