// Least privilege (hil/runtime/privileges.hpp) with injected credentials: root refused unless
// allowed, capabilities or limits for SCHED_FIFO and mlockall, warnings that say how to grant them.
#include "hil/runtime/privileges.hpp"

#include <string>
#include <unistd.h>

#include <gtest/gtest.h>

namespace icub::hil {
namespace {

constexpr std::uint64_t kBoth =
    (std::uint64_t{1} << kCapSysNice) | (std::uint64_t{1} << kCapIpcLock);

ProcessCredentials user(std::uint64_t caps, std::uint64_t rtprio = 0,
                        std::uint64_t memlock = 8u << 20) {
  ProcessCredentials c;
  c.euid = 998;
  c.effective_caps = caps;
  c.rlimit_rtprio = rtprio;
  c.rlimit_memlock = memlock;
  return c;
}

const Finding& get(const PrivilegeReport& r, const std::string& check) {
  for (const Finding& f : r.findings) {
    if (f.check == check) return f;
  }
  ADD_FAILURE() << "no finding " << check;
  static const Finding none;
  return none;
}

TEST(Privileges, RootIsRefusedWithoutTheFlag) {
  ProcessCredentials root = user(~std::uint64_t{0});
  root.euid = 0;
  const PrivilegeReport r = check_privileges(PrivilegeOptions{}, root);
  const Finding& f = get(r, "user");
  EXPECT_EQ(f.severity, Severity::kError);
  for (const char* part : {"unprivileged user `icub`", "LimitRTPRIO and LimitMEMLOCK",
                           "docs/DEPLOYMENT.md", "--allow-root"}) {
    EXPECT_NE(f.message.find(part), std::string::npos) << part << ": " << f.message;
  }
  EXPECT_FALSE(r.ok());
}

TEST(Privileges, RootIsAllowedWithTheFlag) {
  ProcessCredentials root = user(~std::uint64_t{0});
  root.euid = 0;
  PrivilegeOptions o;
  o.allow_root = true;
  const PrivilegeReport r = check_privileges(o, root);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(get(r, "user").severity, Severity::kWarning);
  EXPECT_EQ(get(r, "rt-priority").severity, Severity::kOk);
  EXPECT_EQ(get(r, "memlock").severity, Severity::kOk);
}

TEST(Privileges, CapabilitiesAreEnough) {
  const PrivilegeReport r = check_privileges(PrivilegeOptions{}, user(kBoth));
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.count(Severity::kWarning), 0);
  EXPECT_EQ(get(r, "rt-priority").message, "CAP_SYS_NICE: SCHED_FIFO 80 and CPU affinity");
  EXPECT_EQ(get(r, "memlock").message, "CAP_IPC_LOCK: mlockall");
}

// The unit's way: limits, no capability.
TEST(Privileges, LimitsInsteadOfCapabilities) {
  const PrivilegeReport r =
      check_privileges(PrivilegeOptions{}, user(0, 99, ProcessCredentials::kUnlimited));
  EXPECT_EQ(r.count(Severity::kWarning), 0);
  EXPECT_NE(get(r, "rt-priority").message.find("RLIMIT_RTPRIO 99 >= 80"), std::string::npos);
  EXPECT_NE(get(r, "memlock").message.find("RLIMIT_MEMLOCK unlimited"), std::string::npos);
}

TEST(Privileges, NeitherWarnsWhichAndHowToGrant) {
  const PrivilegeReport r = check_privileges(PrivilegeOptions{}, user(0));
  EXPECT_TRUE(r.ok());  // warnings: the runner then runs without SCHED_FIFO or mlockall
  const Finding& rt = get(r, "rt-priority");
  EXPECT_EQ(rt.severity, Severity::kWarning);
  for (const char* part : {"no CAP_SYS_NICE", "RLIMIT_RTPRIO 0 < 80", "icub-controller.service",
                           "LimitRTPRIO=99", "rtprio 99"}) {
    EXPECT_NE(rt.message.find(part), std::string::npos) << part << ": " << rt.message;
  }
  const Finding& mem = get(r, "memlock");
  EXPECT_EQ(mem.severity, Severity::kWarning);
  for (const char* part :
       {"no CAP_IPC_LOCK", "RLIMIT_MEMLOCK 8388608 bytes", "LimitMEMLOCK=infinity"}) {
    EXPECT_NE(mem.message.find(part), std::string::npos) << part << ": " << mem.message;
  }
  // Only one of the two capabilities: one warning.
  const PrivilegeReport half =
      check_privileges(PrivilegeOptions{}, user(std::uint64_t{1} << kCapSysNice));
  EXPECT_EQ(half.count(Severity::kWarning), 1);
  EXPECT_EQ(get(half, "memlock").severity, Severity::kWarning);
}

TEST(Privileges, ThisProcess) {
  const ProcessCredentials c = current_credentials();
  EXPECT_EQ(c.euid, static_cast<std::uint32_t>(::geteuid()));
  const PrivilegeReport r = check_privileges(true);
  EXPECT_EQ(r.findings.size(), 3U);
  EXPECT_TRUE(r.ok());
}

}  // namespace
}  // namespace icub::hil
