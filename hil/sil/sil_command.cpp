// `icub-sil sil`: starts the plant and the controller processes (hil/sil/sil_modes.hpp).
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ostream>
#include <string>
#include <unistd.h>
#include <vector>

#include <sys/socket.h>
#include <sys/wait.h>

#include "hil/runtime/periodic_schedule.hpp"
#include "hil/sil/sil_modes.hpp"
#include "hil/sil/sil_setup.hpp"
#include "hil/sil/process_link.hpp"

namespace icub::hil {
namespace {

std::vector<std::string> child_args(const SilOptions& o, const char* sub, int fd,
                                    const std::string& csv, const std::string& candump) {
  std::vector<std::string> a = {"icub-sil", sub};
  if (!o.experiment_path.empty()) a.push_back(o.experiment_path);
  a.insert(a.end(),
           {"--mode", sil_detail::mode_name(o.mode), "--session", o.session, "--read-at",
            std::to_string(o.read_at_ms), "--start-delay", std::to_string(o.start_delay_s)});
  if (!o.topology_path.empty()) a.insert(a.end(), {"--topology", o.topology_path});
  if (o.keep_interfaces) a.push_back("--keep-interfaces");
  if (o.max_duration_s > 0.0)
    a.insert(a.end(), {"--max-duration", std::to_string(o.max_duration_s)});
  if (fd >= 0) a.insert(a.end(), {"--lockstep-fd", std::to_string(fd)});
  if (!csv.empty()) a.insert(a.end(), {"--csv", csv});
  if (!candump.empty()) a.insert(a.end(), {"--candump", candump});
  if (!o.progress) a.push_back("--quiet");
  return a;
}

pid_t spawn(const std::vector<std::string>& args, int close_fd) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  if (close_fd >= 0) ::close(close_fd);
  std::vector<char*> argv;
  for (const std::string& s : args) argv.push_back(const_cast<char*>(s.c_str()));
  argv.push_back(nullptr);
  ::execv("/proc/self/exe", argv.data());
  std::fprintf(stderr, "icub-sil sil: exec /proc/self/exe failed: %s\n", std::strerror(errno));
  ::_exit(127);
}

int exit_code(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

}  // namespace

int sil_command(const SilOptions& given, std::ostream& out, std::ostream& err) {
  SilOptions o = given;
  if (o.session == "icub-sil") o.session = "icub-sil-" + std::to_string(::getpid());
  int fds[2] = {-1, -1};
  if (o.mode == SilMode::kLockstep && ::socketpair(AF_UNIX, SOCK_STREAM, 0, fds) != 0) {
    err << "icub-sil sil: socketpair failed: " << std::strerror(errno) << '\n';
    return 2;
  }
  out << "icub-sil sil: SIL mode "
      << (o.mode == SilMode::kPaced  ? "2 (paced, cross-process virtual buses)"
          : o.mode == SilMode::kVcan ? "3 (paced, SocketCAN vcan)"
                                     : "4 (lockstep, SocketCAN vcan)")
      << ", session " << o.session << '\n'
      << std::flush;
  const std::int64_t t_start = monotonic_now_ns();
  const pid_t plant = spawn(child_args(o, "sil-plant", fds[0], o.plant_csv_path, ""), fds[1]);
  const pid_t controller =
      spawn(child_args(o, "sil-controller", fds[1], o.csv_path, o.candump_path), fds[0]);
  if (fds[0] >= 0) {
    ::close(fds[0]);
    ::close(fds[1]);
  }
  int plant_status = -1, controller_status = -1;
  const std::int64_t deadline = t_start + static_cast<std::int64_t>(o.timeout_s * 1e9);
  bool killed = false;
  std::int64_t plant_gone_ns = 0;
  while (plant_status < 0 || controller_status < 0) {
    int st = 0;
    const pid_t p = ::waitpid(-1, &st, WNOHANG);
    if (p == plant) plant_status = exit_code(st);
    if (p == controller) controller_status = exit_code(st);
    if (p > 0) continue;
    if (p < 0 && errno == ECHILD) break;
    if (!killed && monotonic_now_ns() > deadline) {
      err << "icub-sil sil: timeout after " << o.timeout_s << " s: stopping both processes\n";
      if (plant_status < 0) ::kill(plant, SIGKILL);
      if (controller_status < 0) ::kill(controller, SIGKILL);
      killed = true;
    }
    // The plant gone, the controller keeps holding: ask it to stop.
    if (plant_status >= 0 && controller_status < 0 && !killed) {
      if (plant_gone_ns == 0) plant_gone_ns = monotonic_now_ns();
      if (plant_gone_ns > 0 && monotonic_now_ns() - plant_gone_ns > 2'000'000'000) {
        ::kill(controller, SIGTERM);
        plant_gone_ns = -1;  // asked once
      }
    }
    sleep_until_ns(monotonic_now_ns() + 20'000'000);
  }
  const double wall = 1e-9 * static_cast<double>(monotonic_now_ns() - t_start);
  const bool recovered = plant_status == 0;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "icub-sil sil: plant exit %d, controller exit %d, %.1f s wall; recovered: %s\n",
                plant_status, controller_status, wall, recovered ? "yes" : "NO");
  out << buf << std::flush;
  return recovered && controller_status == 0 ? 0 : 1;
}

}  // namespace icub::hil
