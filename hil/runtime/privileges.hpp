// Least privilege for `icub-controller run` (docs/DEPLOYMENT.md): the controller runs as the
// unprivileged user `icub` with SCHED_FIFO and mlockall allowed by RLIMIT_RTPRIO and
// RLIMIT_MEMLOCK, which icub-controller.service sets (LimitRTPRIO=99, LimitMEMLOCK=infinity) with
// no capability at all; CAP_SYS_NICE and CAP_IPC_LOCK do as well. CPU affinity to the process's
// own CPUs needs neither. Running as root is refused unless allowed explicitly (--allow-root).
// The process's credentials are a value, so tests inject the uid and the capabilities.
#pragma once

#include <cstdint>

#include "hil/runtime/preflight.hpp"

namespace icub::hil {

struct ProcessCredentials {
  std::uint32_t euid = 0;
  std::uint64_t effective_caps = 0;  // bit n: capability n (CAP_SYS_NICE 23, CAP_IPC_LOCK 14)
  std::uint64_t rlimit_rtprio = 0;   // soft limit; kUnlimited for RLIM_INFINITY
  std::uint64_t rlimit_memlock = 0;  // soft limit, bytes; kUnlimited for RLIM_INFINITY
  static constexpr std::uint64_t kUnlimited = ~std::uint64_t{0};
};

inline constexpr int kCapIpcLock = 14;
inline constexpr int kCapSysNice = 23;

// This process's effective uid, effective capabilities (capget(2)) and soft limits.
ProcessCredentials current_credentials();

struct PrivilegeOptions {
  bool allow_root = false;
  int rt_priority = 80;  // the SCHED_FIFO priority the runner asks for
  std::uint64_t memlock_bytes = std::uint64_t{1} << 30;  // enough for mlockall without CAP_IPC_LOCK
};

using PrivilegeReport = PreflightReport;

// Findings with check "user", "rt-priority", "memlock" (bus and interface empty): an error as
// root without allow_root; warnings for what the runner will not get (SCHED_FIFO, mlockall).
[[nodiscard]] PrivilegeReport check_privileges(const PrivilegeOptions& options,
                                               const ProcessCredentials& who);
// The same for this process with the default options.
[[nodiscard]] PrivilegeReport check_privileges(bool allow_root);

}  // namespace icub::hil
