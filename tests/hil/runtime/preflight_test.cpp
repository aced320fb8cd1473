// Pre-flight checks (hil/runtime/preflight.hpp) on a fake sysfs tree, with an injected bit timing
// query; the rtnetlink query itself (firmware_if/can_netlink.hpp) on the running kernel's
// interfaces, which have no CAN: its failure path and a non-CAN link.
#include "hil/runtime/preflight.hpp"

#include <string>

#include <gtest/gtest.h>

#include "firmware_if/can_netlink.hpp"
#include "firmware_if/topology.hpp"
#include "tests/hil/runtime/fake_sysfs.hpp"

namespace icub::hil {
namespace {

using firmware_if::CanLinkInfo;
using testing::FakeSysfs;

firmware_if::Topology one_bus(const std::string& iface, double bitrate = 1e6) {
  firmware_if::Topology t;
  t.source = "test";
  firmware_if::BusConfig b;
  b.name = "left_hip";
  b.interface = iface;
  b.bitrate_bps = bitrate;
  t.buses.push_back(b);
  return t;
}

CanLinkInfo real_can(std::uint32_t bitrate) {
  CanLinkInfo l;
  l.exists = true;
  l.kind = "can";
  l.has_bittiming = bitrate != 0;
  l.bitrate_bps = bitrate;
  l.state = firmware_if::CanLinkState::kErrorActive;
  return l;
}

CanLinkInfo vcan() {
  CanLinkInfo l;
  l.exists = true;
  l.kind = "vcan";
  return l;
}

PreflightOptions options(const FakeSysfs& fs, CanLinkInfo link) {
  PreflightOptions o;
  o.root = fs.root();
  o.query_link = [link](const std::string&) { return link; };
  return o;
}

bool has(const PreflightReport& r, const std::string& check) {
  for (const Finding& f : r.findings) {
    if (f.check == check) return true;
  }
  return false;
}

const Finding& get(const PreflightReport& r, const std::string& check) {
  for (const Finding& f : r.findings) {
    if (f.check == check) return f;
  }
  ADD_FAILURE() << "no finding " << check;
  static const Finding none;
  return none;
}

std::string dump(const PreflightReport& r) {
  std::string s;
  for (const Finding& f : r.findings) {
    s += f.bus + " " + f.interface + " " + f.check + " " + severity_name(f.severity) + " " +
         f.message + "\n";
  }
  return s;
}

TEST(Preflight, MissingInterfaceIsAnErrorThatSaysWhatToDo) {
  FakeSysfs fs("missing");
  const PreflightReport r = check_interfaces(one_bus("can3"), options(fs, real_can(1000000)));
  ASSERT_EQ(r.findings.size(), 1U) << dump(r);  // nothing else is checked on a missing interface
  const Finding& f = r.findings[0];
  EXPECT_EQ(f.severity, Severity::kError);
  EXPECT_EQ(f.check, "exists");
  EXPECT_EQ(f.bus, "left_hip");
  EXPECT_EQ(f.interface, "can3");
  EXPECT_NE(f.message.find("can3 (bus left_hip) does not exist"), std::string::npos) << f.message;
  EXPECT_NE(f.message.find("load its driver"), std::string::npos) << f.message;
  EXPECT_FALSE(r.ok());
}

TEST(Preflight, NotCanIsAnError) {
  FakeSysfs fs("not_can");
  fs.add_interface("can3", 1, 0x1003, "up", 1000);  // an Ethernet device under that name
  const PreflightReport r = check_interfaces(one_bus("can3"), options(fs, real_can(1000000)));
  ASSERT_TRUE(has(r, "type")) << dump(r);
  const Finding& f = get(r, "type");
  EXPECT_EQ(f.severity, Severity::kError);
  EXPECT_NE(f.message.find("not a CAN interface (link type 1, CAN is 280)"), std::string::npos)
      << f.message;
  EXPECT_FALSE(has(r, "up"));
}

TEST(Preflight, DownIsAnErrorWithTheBringUpCommand) {
  FakeSysfs fs("down");
  fs.add_interface("can3", 280, 0x80, "down", 1024, true);
  const PreflightReport r = check_interfaces(one_bus("can3"), options(fs, real_can(1000000)));
  ASSERT_TRUE(has(r, "up")) << dump(r);
  const Finding& f = get(r, "up");
  EXPECT_EQ(f.severity, Severity::kError);
  EXPECT_EQ(f.message,
            "can3 (bus left_hip) is down: sudo ip link set can3 up type can bitrate 1000000, or "
            "start icub-can-up.service");
}

TEST(Preflight, UpWithoutCarrierIsAnError) {
  FakeSysfs fs("no_carrier");
  fs.add_interface("can3", 280, 0x81, "down", 1024, true);  // IFF_UP, carrier lost (bus-off)
  const PreflightReport r = check_interfaces(one_bus("can3"), options(fs, real_can(1000000)));
  ASSERT_TRUE(has(r, "up"));
  const Finding& f = get(r, "up");
  EXPECT_EQ(f.severity, Severity::kError);
  EXPECT_NE(f.message.find("up but its link is down (bus-off?)"), std::string::npos) << f.message;
}

TEST(Preflight, LowTxqueuelenIsAWarning) {
  FakeSysfs fs("txq");
  fs.add_interface("can3", 280, 0xc1, "up", 10, true);
  const PreflightReport r = check_interfaces(one_bus("can3"), options(fs, real_can(1000000)));
  ASSERT_TRUE(has(r, "txqueuelen"));
  const Finding& f = get(r, "txqueuelen");
  EXPECT_EQ(f.severity, Severity::kWarning);
  EXPECT_NE(f.message.find("txqueuelen 10 < 128"), std::string::npos) << f.message;
  EXPECT_NE(f.message.find("sudo ip link set can3 txqueuelen 1024"), std::string::npos);
  EXPECT_TRUE(r.ok()) << dump(r);  // a warning, not an error

  PreflightOptions o = options(fs, real_can(1000000));
  o.min_txqueuelen = 8;
  EXPECT_EQ(get(check_interfaces(one_bus("can3"), o), "txqueuelen").severity, Severity::kOk);
}

TEST(Preflight, RealCanAtTheTopologysBitrateIsOk) {
  FakeSysfs fs("real_ok");
  fs.add_interface("can3", 280, 0xc1, "up", 1024, true);
  const PreflightReport r = check_interfaces(one_bus("can3"), options(fs, real_can(1000000)));
  EXPECT_EQ(r.count(Severity::kError) + r.count(Severity::kWarning), 0) << dump(r);
  EXPECT_EQ(get(r, "bitrate").message, "1000000 bit/s");
  EXPECT_EQ(get(r, "can-state").message, "ERROR-ACTIVE");
}

TEST(Preflight, WrongOrMissingBitrateIsAnError) {
  FakeSysfs fs("bitrate");
  fs.add_interface("can3", 280, 0xc1, "up", 1024, true);
  PreflightReport r = check_interfaces(one_bus("can3"), options(fs, real_can(500000)));
  const Finding& f = get(r, "bitrate");
  EXPECT_EQ(f.severity, Severity::kError);
  EXPECT_NE(f.message.find("runs at 500000 bit/s, the topology says 1000000"), std::string::npos)
      << f.message;
  r = check_interfaces(one_bus("can3"), options(fs, real_can(0)));
  EXPECT_EQ(get(r, "bitrate").severity, Severity::kError);
  EXPECT_NE(get(r, "bitrate").message.find("has no bitrate set"), std::string::npos);
}

TEST(Preflight, BusOffAndListenOnlyAreErrors) {
  FakeSysfs fs("bus_off");
  fs.add_interface("can3", 280, 0xc1, "up", 1024, true);
  CanLinkInfo l = real_can(1000000);
  l.state = firmware_if::CanLinkState::kBusOff;
  l.listen_only = true;
  const PreflightReport r = check_interfaces(one_bus("can3"), options(fs, l));
  EXPECT_EQ(get(r, "can-state").severity, Severity::kError);
  EXPECT_EQ(get(r, "ctrlmode").severity, Severity::kError);
  l.state = firmware_if::CanLinkState::kErrorPassive;
  l.listen_only = false;
  const PreflightReport p = check_interfaces(one_bus("can3"), options(fs, l));
  EXPECT_EQ(get(p, "can-state").severity, Severity::kWarning);
  EXPECT_TRUE(p.ok());
}

TEST(Preflight, VcanIsOkAndItsBitrateNotApplicable) {
  FakeSysfs fs("vcan");
  fs.add_vcan("vcan0");
  const PreflightReport r = check_interfaces(one_bus("vcan0"), options(fs, vcan()));
  EXPECT_TRUE(r.ok()) << dump(r);
  EXPECT_EQ(r.count(Severity::kWarning), 0) << dump(r);
  ASSERT_TRUE(has(r, "bitrate"));
  const Finding& f = get(r, "bitrate");
  EXPECT_EQ(f.severity, Severity::kInfo);
  EXPECT_EQ(f.message, "virtual CAN (vcan): bitrate not applicable");
  EXPECT_EQ(get(r, "up").severity, Severity::kOk);  // operstate "unknown" with IFF_UP
}

TEST(Preflight, EveryBusOfTheDefaultTopologyIsChecked) {
  FakeSysfs fs("default");
  const firmware_if::Topology t = firmware_if::default_topology();
  for (const firmware_if::BusConfig& b : t.buses)
    fs.add_interface(b.interface, 280, 0xc1, "up", 1024, true);
  const PreflightReport r = check_interfaces(t, options(fs, real_can(1000000)));
  EXPECT_TRUE(r.ok()) << dump(r);
  EXPECT_EQ(r.findings.size(), t.buses.size() * 6) << dump(r);  // exists type up txq bitrate state
}

TEST(Preflight, TheRealNetlinkQueryOnAFakeTreeWarnsWhenTheKernelLacksTheInterface) {
  FakeSysfs fs("netlink");
  fs.add_vcan("icubnone0");  // in the fake tree, not in the running kernel
  PreflightOptions o;
  o.root = fs.root();  // query_link: the default, firmware_if::query_can_link
  const PreflightReport r = check_interfaces(one_bus("icubnone0"), o);
  ASSERT_TRUE(has(r, "bitrate")) << dump(r);
  const Finding& f = get(r, "bitrate");
  EXPECT_EQ(f.severity, Severity::kWarning);
  EXPECT_NE(f.message.find("cannot read the bit timing over netlink (no such network interface)"),
            std::string::npos)
      << f.message;
}

TEST(Preflight, HostChecks) {
  FakeSysfs fs("host");
  fs.write_file("sys/kernel/realtime", "1");
  fs.write_file("sys/devices/system/cpu/isolated", "2-3");
  fs.write_file("sys/devices/system/cpu/nohz_full", "3");
  fs.write_file("sys/devices/system/cpu/cpu3/cpufreq/scaling_governor", "powersave");
  fs.write_file("sys/devices/system/cpu/smt/active", "1");
  PreflightOptions o;
  o.root = fs.root();
  o.controller_cpu = 3;
  PreflightReport r = check_host(o);
  EXPECT_EQ(get(r, "rt-kernel").severity, Severity::kOk) << dump(r);
  EXPECT_EQ(get(r, "isolcpus").severity, Severity::kOk);
  EXPECT_EQ(get(r, "nohz_full").severity, Severity::kOk);
  EXPECT_EQ(get(r, "governor").severity, Severity::kWarning);
  EXPECT_NE(get(r, "governor").message.find("echo performance | sudo tee"), std::string::npos);
  EXPECT_EQ(get(r, "smt").severity, Severity::kWarning);
  EXPECT_TRUE(r.ok());

  o.controller_cpu = 1;  // not isolated, no cpu1 directory
  fs.write_file("sys/devices/system/cpu/cpu1/online", "1");
  r = check_host(o);
  EXPECT_EQ(get(r, "isolcpus").severity, Severity::kWarning);
  EXPECT_NE(get(r, "isolcpus").message.find("isolcpus=1 nohz_full=1 rcu_nocbs=1"),
            std::string::npos);
  EXPECT_EQ(get(r, "governor").severity, Severity::kInfo);

  FakeSysfs plain("host_plain");
  o.root = plain.root();
  r = check_host(o);
  EXPECT_EQ(get(r, "rt-kernel").severity, Severity::kWarning);
  EXPECT_NE(get(r, "rt-kernel").message.find("linux-image-rt-amd64"), std::string::npos);
}

TEST(Preflight, CpuList) {
  EXPECT_EQ(parse_cpu_list("0-2,5\n"), (std::vector<int>{0, 1, 2, 5}));
  EXPECT_EQ(parse_cpu_list(""), std::vector<int>{});
  EXPECT_EQ(parse_cpu_list("3,x,7-8"), (std::vector<int>{3, 7, 8}));
}

TEST(CanNetlink, NoSuchInterface) {
  const CanLinkInfo l = firmware_if::query_can_link("icubnone0");
  EXPECT_FALSE(l.exists);
  EXPECT_EQ(l.error, "no such network interface");
  EXPECT_FALSE(l.has_bittiming);
}

TEST(CanNetlink, BadNames) {
  EXPECT_NE(firmware_if::query_can_link("").error.find("an interface name of 1 to 15"),
            std::string::npos);
  EXPECT_NE(firmware_if::query_can_link("a_name_far_too_long").error.find("found"),
            std::string::npos);
}

TEST(CanNetlink, LoopbackIsALinkWithoutCanData) {
  const CanLinkInfo l = firmware_if::query_can_link("lo");
  EXPECT_TRUE(l.error.empty()) << l.error;
  EXPECT_TRUE(l.exists);
  EXPECT_FALSE(l.is_virtual());
  EXPECT_FALSE(l.has_bittiming);
  EXPECT_EQ(l.state, firmware_if::CanLinkState::kUnknown);
}

}  // namespace
}  // namespace icub::hil
