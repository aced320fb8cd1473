#include "hil/runtime/privileges.hpp"

#include <string>
#include <unistd.h>

#include <linux/capability.h>
#include <sys/resource.h>
#include <sys/syscall.h>

namespace icub::hil {
namespace {

std::uint64_t limit_value(rlim_t v) {
  return v == RLIM_INFINITY ? ProcessCredentials::kUnlimited : static_cast<std::uint64_t>(v);
}

std::string limit_text(std::uint64_t v) {
  return v == ProcessCredentials::kUnlimited ? "unlimited" : std::to_string(v);
}

bool has_cap(const ProcessCredentials& c, int cap) { return ((c.effective_caps >> cap) & 1U) != 0; }

static_assert(CAP_SYS_NICE == kCapSysNice && CAP_IPC_LOCK == kCapIpcLock);

}  // namespace

ProcessCredentials current_credentials() {
  ProcessCredentials c;
  c.euid = static_cast<std::uint32_t>(::geteuid());
  __user_cap_header_struct header{};
  header.version = _LINUX_CAPABILITY_VERSION_3;
  header.pid = 0;
  __user_cap_data_struct data[_LINUX_CAPABILITY_U32S_3]{};
  if (::syscall(SYS_capget, &header, data) == 0) {
    c.effective_caps = static_cast<std::uint64_t>(data[0].effective) |
                       static_cast<std::uint64_t>(data[1].effective) << 32;
  }
  rlimit l{};
  if (::getrlimit(RLIMIT_RTPRIO, &l) == 0) c.rlimit_rtprio = limit_value(l.rlim_cur);
  if (::getrlimit(RLIMIT_MEMLOCK, &l) == 0) c.rlimit_memlock = limit_value(l.rlim_cur);
  return c;
}

PrivilegeReport check_privileges(const PrivilegeOptions& o, const ProcessCredentials& c) {
  PrivilegeReport r;
  auto add = [&r](Severity s, const char* check, const std::string& message) {
    r.findings.push_back({s, "", "", check, message});
  };
  const std::string grant =
      "start it through icub-controller.service (User=icub, LimitRTPRIO=99, "
      "LimitMEMLOCK=infinity; docs/DEPLOYMENT.md)";

  if (c.euid == 0 && !o.allow_root) {
    add(Severity::kError, "user",
        "running as root is refused: run as the unprivileged user `icub`, SCHED_FIFO and mlockall "
        "through LimitRTPRIO and LimitMEMLOCK (icub-controller.service; see docs/DEPLOYMENT.md), "
        "or pass --allow-root");
  } else if (c.euid == 0) {
    add(Severity::kWarning, "user", "running as root (--allow-root)");
  } else {
    add(Severity::kOk, "user", "uid " + std::to_string(c.euid) + " (not root)");
  }

  const std::string prio = std::to_string(o.rt_priority);
  if (has_cap(c, kCapSysNice)) {
    add(Severity::kOk, "rt-priority", "CAP_SYS_NICE: SCHED_FIFO " + prio + " and CPU affinity");
  } else if (c.rlimit_rtprio != ProcessCredentials::kUnlimited &&
             c.rlimit_rtprio < static_cast<std::uint64_t>(o.rt_priority)) {
    add(Severity::kWarning, "rt-priority",
        "no CAP_SYS_NICE and RLIMIT_RTPRIO " + limit_text(c.rlimit_rtprio) + " < " + prio +
            ": SCHED_FIFO will be refused and the loop runs under the normal scheduler "
            "(milliseconds of jitter): " +
            grant + ", or `icub - rtprio 99` in /etc/security/limits.d/icub.conf, or CAP_SYS_NICE");
  } else {
    add(Severity::kOk, "rt-priority",
        "RLIMIT_RTPRIO " + limit_text(c.rlimit_rtprio) + " >= " + prio +
            ": SCHED_FIFO allowed without CAP_SYS_NICE");
  }

  if (has_cap(c, kCapIpcLock)) {
    add(Severity::kOk, "memlock", "CAP_IPC_LOCK: mlockall");
  } else if (c.rlimit_memlock != ProcessCredentials::kUnlimited &&
             c.rlimit_memlock < o.memlock_bytes) {
    add(Severity::kWarning, "memlock",
        "no CAP_IPC_LOCK and RLIMIT_MEMLOCK " + limit_text(c.rlimit_memlock) + " bytes < " +
            std::to_string(o.memlock_bytes) +
            ": mlockall will fail and page faults can stall the loop: " + grant +
            ", or `icub - memlock unlimited` in /etc/security/limits.d/icub.conf, or "
            "CAP_IPC_LOCK");
  } else {
    add(Severity::kOk, "memlock",
        "RLIMIT_MEMLOCK " + limit_text(c.rlimit_memlock) + ": mlockall allowed");
  }
  return r;
}

PrivilegeReport check_privileges(bool allow_root) {
  PrivilegeOptions o;
  o.allow_root = allow_root;
  return check_privileges(o, current_credentials());
}

}  // namespace icub::hil
