// `icub-controller run` before it sends anything: root is refused without --allow-root; a missing
// interface stops it at the pre-flight checks; a bad topology file names itself (exit 2); on a
// kernel without CAN the sockets' error says so; a bad configuration file or start-up is refused
// (exit 2) naming the file and field. Credentials and sysfs are injected, so the
// outcome does not depend on who runs the test.
#include "hil/apps/robot_command.hpp"

#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>

#include "firmware_if/socketcan.hpp"
#include "hil/runtime/supervisor_link.hpp"

namespace icub::hil {
namespace {

ProcessCredentials root() { return {}; }
ProcessCredentials icub_user() {
  ProcessCredentials c;
  c.euid = 1000;
  c.effective_caps = (1ull << kCapSysNice) | (1ull << kCapIpcLock);
  c.rlimit_rtprio = 99;
  c.rlimit_memlock = ProcessCredentials::kUnlimited;
  return c;
}

int run(const RobotOptions& o, std::string& out, std::string& err) {
  std::ostringstream so, se;
  const int status = robot_command(o, so, se);
  out = so.str();
  err = se.str();
  return status;
}

TEST(RobotCommand, RootIsRefusedWithoutAllowRoot) {
  RobotOptions o;
  o.credentials = root;
  o.skip_preflight = true;
  std::string out, err;
  EXPECT_EQ(run(o, out, err), 1);
  EXPECT_NE(out.find("--allow-root"), std::string::npos) << out;
  EXPECT_NE(err.find("nothing was sent"), std::string::npos) << err;
}

TEST(RobotCommand, AMissingInterfaceStopsItAtThePreflight) {
  RobotOptions o;
  o.credentials = icub_user;
  o.preflight.root = "/nonexistent-sysfs";  // no interface at all
  std::string out, err;
  EXPECT_EQ(run(o, out, err), 1);
  EXPECT_NE(out.find("can0 (bus torso) does not exist"), std::string::npos) << out;
  EXPECT_NE(err.find("pre-flight error(s)"), std::string::npos) << err;
}

TEST(RobotCommand, ABadTopologyFileNamesItself) {
  RobotOptions o;
  o.credentials = icub_user;
  o.topology_path = "/nonexistent/topology.yaml";
  std::string out, err;
  EXPECT_EQ(run(o, out, err), 2);
  EXPECT_NE(err.find("/nonexistent/topology.yaml"), std::string::npos) << err;
}

TEST(RobotCommand, AConfigurationFileIsValidatedBeforeAnythingIsOpened) {
  const std::string dir = ::testing::TempDir();
  const std::string bad_field = dir + "/robot_config_bad_ramp.yaml";
  std::ofstream(bad_field) << "controller:\n  gain_ramp_s: -1\n";
  const std::string bad_rate = dir + "/robot_config_100hz.yaml";
  std::ofstream(bad_rate) << "controller:\n  period_s: 0.01\n  estimator:\n    period_s: 0.01\n";
  RobotOptions o;
  o.credentials = icub_user;
  o.skip_preflight = true;
  std::string out, err;
  o.config_path = bad_field;
  EXPECT_EQ(run(o, out, err), 2);
  EXPECT_NE(err.find(bad_field), std::string::npos) << err;
  EXPECT_NE(err.find(bad_field +
                     ":2: controller.gain_ramp_s: expected a finite number in [0, 600], got '-1'"),
            std::string::npos)
      << err;
  o.config_path = bad_rate;
  EXPECT_EQ(run(o, out, err), 2);
  EXPECT_NE(err.find(bad_rate + ": controller.period_s: 0.01 s (100 Hz), but the topology"),
            std::string::npos)
      << err;
  o.config_path = "/nonexistent/robot.yaml";
  EXPECT_EQ(run(o, out, err), 2);
  EXPECT_NE(err.find("/nonexistent/robot.yaml"), std::string::npos) << err;
  o.config_path.clear();
  o.startup = "sideways";
  EXPECT_EQ(run(o, out, err), 2);
  EXPECT_NE(err.find("--startup: expected crane or standing"), std::string::npos) << err;
  o.startup = "standing";
  // A stretched clock on the robot's own CAN buses (can0..) is refused, naming the bus.
  o.time_scale = 10.0;
  EXPECT_EQ(run(o, out, err), 2);
  EXPECT_NE(err.find("bus torso is on can0"), std::string::npos) << err;
  o.time_scale = 0.5;
  EXPECT_EQ(run(o, out, err), 2);
  EXPECT_NE(err.find("runner.time_scale (--time-scale): expected 1 to 1000, got 0.5"),
            std::string::npos)
      << err;
  // The deadline override is below the period, as the file's is (1 ms at 1 kHz).
  o.time_scale.reset();
  o.hard_deadline_ms = 1.0;
  EXPECT_EQ(run(o, out, err), 2);
  EXPECT_NE(err.find("--deadline-ms: expected a deadline below the control period (1 ms; 0: "
                     "none), got 1"),
            std::string::npos)
      << err;
}

TEST(RobotCommand, AMissingSupervisorIsNamed) {
  RobotOptions o;
  o.credentials = icub_user;
  o.skip_preflight = true;
  o.supervisor = "icub-test-no-supervisor-" + std::to_string(::getpid());
  o.supervisor_wait_s = 0.05;
  std::string out, err;
  EXPECT_EQ(run(o, out, err), 1);
  EXPECT_NE(err.find("/" + o.supervisor), std::string::npos) << err;
}

TEST(RobotCommand, AFinishedRunsSupervisorSegmentIsRefused) {
  const std::string name = "icub-test-finished-supervisor-" + std::to_string(::getpid());
  SupervisorSegment left_behind(name, true);
  left_behind.publish_grid(1, 0.0, 1'000'000);
  left_behind.set_controller_done();
  RobotOptions o;
  o.credentials = icub_user;
  o.skip_preflight = true;
  o.supervisor = name;
  o.supervisor_wait_s = 0.05;
  std::string out, err;
  EXPECT_EQ(run(o, out, err), 1);
  EXPECT_NE(err.find("/" + name + ": the segment belongs to a run that has ended"),
            std::string::npos)
      << err;
}

TEST(RobotCommand, WithoutKernelCanTheSocketSaysSo) {
  if (firmware_if::kernel_has_can()) GTEST_SKIP() << "this kernel has CAN";
  RobotOptions o;
  o.credentials = icub_user;
  o.skip_preflight = true;
  std::string out, err;
  EXPECT_EQ(run(o, out, err), 1);
  EXPECT_NE(err.find("can0"), std::string::npos) << err;
}

}  // namespace
}  // namespace icub::hil
