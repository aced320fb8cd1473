// syscall_filter_exec: runs a program under a system-call allow-list, as a unit's
// SystemCallFilter= with SystemCallErrorNumber=EPERM does, and reports every call the list
// refused (tests/hil/apps/unit_syscall_filter_test.sh; a test tool, never installed).
//
//   syscall_filter_exec --allow FILE [--report FILE] [--like-unit] -- PROGRAM [ARGS...]
//
// FILE holds the allowed calls, one name a line (the sets already expanded). Every other call of
// the native architecture fails with EPERM, as under the unit; other architectures are killed
// (SystemCallArchitectures=native). The refusal is observed without changing it: the default
// action is a user notification (SECCOMP_RET_USER_NOTIF), which this process, the program's
// parent, answers with -EPERM after counting the call. A refusal the program handles (a warning,
// a fallback) would otherwise pass unseen; and a kernel EPERM (no privilege for SCHED_FIFO) is not
// counted, since it never reaches the filter. Exit status: the program's (128 + signal when
// killed), or 3 when it exited 0 but a call was refused; 2 for a usage or set-up error.
//
// --like-unit: no capability at all (CapabilityBoundingSet= empty), and RLIMIT_RTPRIO 99 and
// RLIMIT_MEMLOCK unlimited (LimitRTPRIO=, LimitMEMLOCK=) where they can be raised, so that
// SCHED_FIFO and mlockall succeed through the limits as in the unit. Where they cannot (a hard
// limit below, no CAP_SYS_RESOURCE) the kernel refuses both with its own error, after the filter
// let the calls through: the program then runs on without them, as it does under such a unit.
#include <array>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <poll.h>
#include <seccomp.h>
#include <set>
#include <string>
#include <unistd.h>
#include <vector>

#include <linux/capability.h>
#include <linux/seccomp.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <sys/wait.h>

namespace {

volatile std::sig_atomic_t g_child = 0;
extern "C" void forward(int sig) {
  if (g_child > 0) ::kill(static_cast<pid_t>(g_child), sig);
}

int usage() {
  std::fprintf(stderr,
               "usage: syscall_filter_exec --allow FILE [--report FILE] [--like-unit] -- "
               "PROGRAM [ARGS...]\n");
  return 2;
}

// The unit's limits; true when both are in place.
bool unit_limits() {
  const rlimit rtprio{99, 99};
  const rlimit memlock{RLIM_INFINITY, RLIM_INFINITY};
  bool ok = true;
  if (::setrlimit(RLIMIT_RTPRIO, &rtprio) != 0) {
    std::fprintf(stderr, "syscall_filter_exec: RLIMIT_RTPRIO 99 refused (%s)\n",
                 std::strerror(errno));
    ok = false;
  }
  if (::setrlimit(RLIMIT_MEMLOCK, &memlock) != 0) {
    std::fprintf(stderr, "syscall_filter_exec: RLIMIT_MEMLOCK unlimited refused (%s)\n",
                 std::strerror(errno));
    ok = false;
  }
  return ok;
}

// An empty bounding set and no capability, kept across the exec even for root. Up to bit 63: the
// running kernel may know more capabilities than these headers (EINVAL past its last). Without
// CAP_SETPCAP (not root) the bounding set stays, but the process has no capability to lose, and
// no-new-privileges keeps the exec from granting any.
bool drop_capabilities() {
  for (int cap = 0; cap < 64; ++cap) {
    if (::prctl(PR_CAPBSET_DROP, cap, 0, 0, 0) != 0 && errno != EINVAL && errno != EPERM) {
      return false;
    }
  }
  ::prctl(PR_CAP_AMBIENT, PR_CAP_AMBIENT_CLEAR_ALL, 0, 0, 0);
  __user_cap_header_struct header{_LINUX_CAPABILITY_VERSION_3, 0};
  std::array<__user_cap_data_struct, _LINUX_CAPABILITY_U32S_3> data{};
  return ::syscall(SYS_capset, &header, data.data()) == 0;
}

// One byte with room for one descriptor (SCM_RIGHTS), for sendmsg and recvmsg.
struct FdMessage {
  char byte = 0;
  iovec iov{&byte, 1};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(int))] = {};
  msghdr msg{};
  FdMessage() {
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
  }
  FdMessage(const FdMessage&) = delete;
  FdMessage& operator=(const FdMessage&) = delete;
};

// The child: the filter, the listener handed to the parent over `sock`, then the program.
[[noreturn]] void run_child(scmp_filter_ctx ctx, int sock, char** argv) {
  if (int rc = seccomp_load(ctx); rc != 0) {
    std::fprintf(stderr, "syscall_filter_exec: seccomp_load failed: %s\n", std::strerror(-rc));
    ::_exit(2);
  }
  // From here on only allowed calls until the parent listens (sendmsg is checked to be one).
  const int fd = seccomp_notify_fd(ctx);
  FdMessage m;
  cmsghdr* c = CMSG_FIRSTHDR(&m.msg);
  c->cmsg_level = SOL_SOCKET;
  c->cmsg_type = SCM_RIGHTS;
  c->cmsg_len = CMSG_LEN(sizeof(int));
  std::memcpy(CMSG_DATA(c), &fd, sizeof fd);
  if (::sendmsg(sock, &m.msg, 0) != 1) ::_exit(2);
  ::close(fd);
  ::close(sock);
  ::execvp(argv[0], argv);
  std::fprintf(stderr, "syscall_filter_exec: exec %s failed: %s\n", argv[0], std::strerror(errno));
  ::_exit(127);
}

int receive_fd(int sock) {
  FdMessage m;
  if (::recvmsg(sock, &m.msg, 0) != 1) return -1;
  cmsghdr* c = CMSG_FIRSTHDR(&m.msg);
  if (c == nullptr || c->cmsg_type != SCM_RIGHTS) return -1;
  int fd = -1;
  std::memcpy(&fd, CMSG_DATA(c), sizeof fd);
  return fd;
}

// Answers every notification with EPERM until no process uses the filter; the refusals by
// system call number, the child's wait status in `status`. The filter is released when its last
// process is reaped, so the child is reaped here, between notifications.
std::map<int, long> serve(int fd, pid_t child, int& status) {
  std::map<int, long> refused;
  seccomp_notif* req = nullptr;
  seccomp_notif_resp* resp = nullptr;
  if (seccomp_notify_alloc(&req, &resp) != 0) return refused;
  seccomp_notif_sizes sizes{};
  if (::syscall(SYS_seccomp, SECCOMP_GET_NOTIF_SIZES, 0, &sizes) != 0) {
    sizes.seccomp_notif = sizeof *req;
    sizes.seccomp_notif_resp = sizeof *resp;
  }
  bool reaped = false;
  for (;;) {
    if (!reaped) {
      int st = 0;
      const pid_t p = ::waitpid(child, &st, WNOHANG);
      if (p == child) status = st;
      reaped = p == child || (p < 0 && errno == ECHILD);
    }
    pollfd p{fd, POLLIN, 0};
    const int n = ::poll(&p, 1, reaped ? 200 : 20);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 || (n == 0 && reaped)) break;  // reaped and quiet: only its own processes used it
    if (n == 0) continue;
    if ((p.revents & POLLIN) != 0) {
      std::memset(req, 0, sizes.seccomp_notif);
      if (seccomp_notify_receive(fd, req) != 0) continue;  // the caller died meanwhile
      ++refused[req->data.nr];
      std::memset(resp, 0, sizes.seccomp_notif_resp);
      resp->id = req->id;
      resp->error = -EPERM;
      seccomp_notify_respond(fd, resp);
      continue;
    }
    if ((p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) break;  // no process left under it
  }
  seccomp_notify_free(req, resp);
  if (!reaped) {
    while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
    }
  }
  return refused;
}

// The filter: the calls of the file at `path` allowed, every other one notified; nullptr (said
// why) when the file cannot be read or lacks a call this tool needs.
scmp_filter_ctx build_filter(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "syscall_filter_exec: cannot read %s\n", path.c_str());
    return nullptr;
  }
  scmp_filter_ctx ctx = seccomp_init(SCMP_ACT_NOTIFY);
  if (ctx == nullptr) {
    std::fprintf(stderr, "syscall_filter_exec: seccomp_init failed\n");
    return nullptr;
  }
  std::set<std::string> allowed;
  int added = 0, unknown = 0;
  for (std::string name; std::getline(in, name);) {
    if (name.empty() || !allowed.insert(name).second) continue;
    const int nr = seccomp_syscall_resolve_name(name.c_str());
    // Calls libseccomp does not know, or not of this architecture: systemd skips them too.
    if (nr == __NR_SCMP_ERROR || nr < 0 || seccomp_rule_add(ctx, SCMP_ACT_ALLOW, nr, 0) != 0) {
      ++unknown;
      continue;
    }
    ++added;
  }
  for (const char* needed : {"execve", "sendmsg", "close"}) {
    if (allowed.count(needed) == 0) {
      std::fprintf(stderr,
                   "syscall_filter_exec: the list does not allow %s, which this tool needs "
                   "between the filter and the program\n",
                   needed);
      seccomp_release(ctx);
      return nullptr;
    }
  }
  std::fprintf(stderr,
               "syscall_filter_exec: %d calls allowed (%d names not on this architecture), "
               "every other one EPERM\n",
               added, unknown);
  return ctx;
}

// "refused NAME (NR): N time(s)" lines, or "no call refused".
std::string report_text(const std::map<int, long>& refused) {
  if (refused.empty()) return "no call refused\n";
  std::string report;
  for (const auto& [nr, count] : refused) {
    char* name = seccomp_syscall_resolve_num_arch(SCMP_ARCH_NATIVE, nr);
    report += "refused " + std::string(name != nullptr ? name : "?") + " (" + std::to_string(nr) +
              "): " + std::to_string(count) + " time(s)\n";
    std::free(name);
  }
  return report;
}

}  // namespace

int main(int argc, char** argv) {
  std::string allow_path, report_path;
  bool like_unit = false;
  int i = 1;
  for (; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--") {
      ++i;
      break;
    }
    if (a == "--allow" && i + 1 < argc) {
      allow_path = argv[++i];
    } else if (a == "--report" && i + 1 < argc) {
      report_path = argv[++i];
    } else if (a == "--like-unit") {
      like_unit = true;
    } else {
      return usage();
    }
  }
  if (allow_path.empty() || i >= argc) return usage();
  scmp_filter_ctx ctx = build_filter(allow_path);
  if (ctx == nullptr) return 2;

  if (like_unit) {
    const bool limits = unit_limits();
    if (!drop_capabilities()) {
      std::fprintf(stderr, "syscall_filter_exec: cannot drop the capabilities: %s\n",
                   std::strerror(errno));
      return 2;
    }
    std::fprintf(stderr, "syscall_filter_exec: no capability; %s\n",
                 limits ? "RLIMIT_RTPRIO 99, RLIMIT_MEMLOCK unlimited"
                        : "the limits as they were (SCHED_FIFO and mlockall will be refused by "
                          "the kernel)");
  }

  int socks[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, socks) != 0) return 2;
  const pid_t child = ::fork();
  if (child < 0) return 2;
  if (child == 0) {
    ::close(socks[0]);
    run_child(ctx, socks[1], argv + i);
  }
  g_child = child;
  ::close(socks[1]);
  struct sigaction sa {};
  sa.sa_handler = forward;
  ::sigaction(SIGTERM, &sa, nullptr);
  ::sigaction(SIGINT, &sa, nullptr);
  const int fd = receive_fd(socks[0]);
  ::close(socks[0]);
  std::map<int, long> refused;
  int status = 0;
  if (fd >= 0) {
    refused = serve(fd, child, status);
    ::close(fd);
  } else {
    std::fprintf(stderr, "syscall_filter_exec: no listener from the child\n");
    while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
    }
  }
  seccomp_release(ctx);

  const std::string report = report_text(refused);
  std::fprintf(stderr, "syscall_filter_exec: %s", report.c_str());
  if (!report_path.empty()) std::ofstream(report_path, std::ios::app) << report;
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  if (fd < 0) return 2;
  return code == 0 && !refused.empty() ? 3 : code;
}
