// `icub-sil sil`: starts the plant and the controller processes (hil/sil/sil_modes.hpp): in
// modes 2 and 3 the controller is the icub-controller program, in mode 4 icub-sil's lockstep one.
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <vector>

#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <yaml-cpp/yaml.h>

#include "firmware_if/yaml_reader.hpp"
#include "hil/runtime/periodic_schedule.hpp"
#include "hil/runtime/robot_config.hpp"
#include "hil/sil/process_link.hpp"
#include "hil/sil/sil_modes.hpp"
#include "hil/sil/sil_setup.hpp"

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
  if (o.time_scale != 1.0) a.insert(a.end(), {"--time-scale", std::to_string(o.time_scale)});
  if (o.strict_latency) a.push_back("--strict-latency");
  if (o.max_duration_s > 0.0)
    a.insert(a.end(), {"--max-duration", std::to_string(o.max_duration_s)});
  if (fd >= 0) a.insert(a.end(), {"--lockstep-fd", std::to_string(fd)});
  if (!csv.empty()) a.insert(a.end(), {"--csv", csv});
  if (!candump.empty()) a.insert(a.end(), {"--candump", candump});
  if (!o.progress) a.push_back("--quiet");
  return a;
}

// The child's pid, or -1 (errno set) when fork fails.
pid_t spawn(const std::string& exe, const std::vector<std::string>& args, int close_fd) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  if (close_fd >= 0) ::close(close_fd);
  std::vector<char*> argv;
  for (const std::string& s : args) argv.push_back(const_cast<char*>(s.c_str()));
  argv.push_back(nullptr);
  ::execv(exe.c_str(), argv.data());
  std::fprintf(stderr, "icub-sil sil: exec %s failed: %s\n", exe.c_str(), std::strerror(errno));
  ::_exit(127);
}

// icub-controller: $ICUB_CONTROLLER, else beside this program.
std::string controller_program() {
  if (const char* env = std::getenv("ICUB_CONTROLLER"); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot read /proc/self/exe: " + ec.message());
  const std::filesystem::path exe = self.parent_path() / "icub-controller";
  if (::access(exe.c_str(), X_OK) != 0) {
    throw std::runtime_error(exe.string() +
                             ": not found (build the icub-controller target, or set "
                             "ICUB_CONTROLLER to the program)");
  }
  return exe.string();
}

// The topology icub-controller runs on: the experiment's, each bus's interface what the plant
// opens (paced: the shared virtual bus /<session>-<bus>; vcan: vcan0.. unless kept).
void write_controller_topology(const SilOptions& o, const std::string& path) {
  const firmware_if::Topology t = sil_detail::topology(o);  // validated, interfaces renamed
  YAML::Node root =
      o.topology_path.empty()
          ? YAML::Load(firmware_if::default_topology_yaml())
          : yaml::load_document(yaml::read_text_file(o.topology_path, "topology"), o.topology_path);
  YAML::Node buses = root["buses"];
  for (std::size_t b = 0; b < t.buses.size(); ++b) {
    if (o.mode == SilMode::kPaced) {
      buses[b]["interface"] = sil_detail::bus_segment_name(o, t.buses[b]);
      buses[b]["transport"] = "shared_memory";
    } else {
      buses[b]["interface"] = t.buses[b].interface;
      buses[b]["transport"] = "socketcan";
    }
  }
  YAML::Emitter out;
  out << root;
  std::ofstream f(path);
  f << "# Written by icub-sil sil for icub-controller (session " << o.session << ")\n"
    << out.c_str() << '\n';
  if (!f) throw std::runtime_error(path + ": cannot write the controller's topology");
}

// The robot configuration icub-controller runs with: the experiment's controller (every field its
// file sets), the boards straight to torque mode (the plant starts standing), the lenient overrun
// policy (a SIL host is no real-time machine); the rest the robot's defaults.
void write_controller_config(const PushExperiment& e, const std::string& path) {
  RobotConfig c = default_robot_config();
  c.controller = experiment_controller_config(e);
  c.startup.crane.enabled = false;
  c.runner.overrun.policy = OverrunPolicy::kLenient;
  std::ofstream f(path);
  f << "# Written by icub-sil sil for icub-controller: the experiment's controller\n"
    << write_robot_config(c);
  if (!f) throw std::runtime_error(path + ": cannot write the controller's configuration");
}

std::vector<std::string> controller_args(const SilOptions& o, const PushExperiment& e,
                                         const std::string& topology_path,
                                         const std::string& config_path) {
  std::vector<std::string> a = {"icub-controller",  "run",
                                "--topology",       topology_path,
                                "--config",         config_path,
                                "--supervisor",     sil_detail::supervisor_segment(o),
                                "--sync-offset-ms", std::to_string(o.read_at_ms),
                                "--duration",       std::to_string(e.max_duration_s + 5.0)};
  if (::geteuid() == 0) a.push_back("--allow-root");  // the SIL's own processes, not the robot
  if (o.time_scale != 1.0) a.insert(a.end(), {"--time-scale", std::to_string(o.time_scale)});
  if (!o.csv_path.empty()) a.insert(a.end(), {"--csv", o.csv_path, "--csv-every", "1"});
  if (!o.candump_path.empty()) a.insert(a.end(), {"--candump", o.candump_path});
  if (!o.progress) a.push_back("--quiet");
  return a;
}

// A private directory for the files written for icub-controller, removed with everything in it.
class RunDirectory {
 public:
  explicit RunDirectory(const std::string& session) {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern =
        std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/" + session + "-XXXXXX";
    if (::mkdtemp(pattern.data()) == nullptr) {
      throw std::runtime_error(pattern + ": cannot create a directory: " + std::strerror(errno));
    }
    path_ = pattern;
  }
  RunDirectory(const RunDirectory&) = delete;
  RunDirectory& operator=(const RunDirectory&) = delete;
  ~RunDirectory() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const char* name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// The session's shared memory segments (the supervisor link, the paced mode's buses): a process
// killed on the timeout leaves them behind.
void remove_segments(const SilOptions& o) noexcept {
  try {
    std::string supervisor = "/";  // appended: GCC 12's -Wrestrict misfires on "/" + ...
    supervisor += sil_detail::supervisor_segment(o);
    ::shm_unlink(supervisor.c_str());
    if (o.mode != SilMode::kPaced) return;
    for (const firmware_if::BusConfig& b : sil_detail::topology(o).buses) {
      ::shm_unlink(sil_detail::bus_segment(o, b).c_str());
    }
  } catch (const std::exception&) {
    // A session or topology the children refused: they created no segment.
  }
}

// SIGINT/SIGTERM to icub-sil sil: passed on to both processes (each stops as it does on its
// own), the files and segments still removed.
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int sig) { g_signal = sig; }

int exit_code(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

// The two processes' exit codes, once both have ended: SIGINT/SIGTERM to this process passed on
// to them; past the timeout (wall time) both killed; one gone, the other asked to stop after 2 s.
struct Exits {
  int plant = -1, controller = -1;
};
Exits wait_for_both(pid_t plant, pid_t controller_pid, std::int64_t t_start, double timeout_s,
                    std::ostream& err) {
  int plant_status = -1, controller_status = -1;
  const std::int64_t deadline = t_start + static_cast<std::int64_t>(timeout_s * 1e9);
  bool killed = false, forwarded = false;
  std::int64_t first_gone_ns = 0;
  while (plant_status < 0 || controller_status < 0) {
    int st = 0;
    const pid_t p = ::waitpid(-1, &st, WNOHANG);
    if (p > 0 && p == plant) plant_status = exit_code(st);
    if (p > 0 && p == controller_pid) controller_status = exit_code(st);
    if (p > 0) continue;
    if (p < 0 && errno == ECHILD) break;
    if (g_signal != 0 && !forwarded) {
      if (plant_status < 0) ::kill(plant, SIGTERM);
      if (controller_status < 0) ::kill(controller_pid, SIGTERM);
      forwarded = true;
    }
    if (!killed && monotonic_now_ns() > deadline) {
      err << "icub-sil sil: timeout after " << timeout_s << " s: stopping both processes\n";
      if (plant_status < 0) ::kill(plant, SIGKILL);
      if (controller_status < 0) ::kill(controller_pid, SIGKILL);
      killed = true;
    }
    // One process gone, the other keeps running (the controller holding, the plant simulating
    // a robot nobody controls): ask it to stop, once.
    if ((plant_status >= 0) != (controller_status >= 0) && !killed) {
      if (first_gone_ns == 0) first_gone_ns = monotonic_now_ns();
      if (first_gone_ns > 0 && monotonic_now_ns() - first_gone_ns > 2'000'000'000) {
        ::kill(plant_status < 0 ? plant : controller_pid, SIGTERM);
        first_gone_ns = -1;
      }
    }
    sleep_until_ns(monotonic_now_ns() + 20'000'000);
  }
  return {plant_status, controller_status};
}

}  // namespace

int sil_command(const SilOptions& given, std::ostream& out, std::ostream& err) {
  SilOptions o = given;
  if (o.session == "icub-sil") o.session = "icub-sil-" + std::to_string(::getpid());
  if (o.mode == SilMode::kLockstep && (!o.csv_path.empty() || !o.candump_path.empty())) {
    err << "icub-sil sil: error: --csv and --candump are the controller's logs, which the "
           "lockstep mode does not write; --plant-csv logs the plant\n";
    return 2;
  }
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
  // Modes 2 and 3: the controller is the deployed program, on a topology and a configuration
  // written for it.
  std::string controller_exe = "/proc/self/exe";
  std::vector<std::string> controller;
  std::unique_ptr<RunDirectory> dir;
  try {
    if (o.mode == SilMode::kLockstep) {
      controller = child_args(o, "sil-controller", fds[1], o.csv_path, o.candump_path);
    } else {
      controller_exe = controller_program();
      dir = std::make_unique<RunDirectory>(o.session);
      const PushExperiment e = sil_detail::experiment(o);
      write_controller_topology(o, dir->file("topology.yaml"));
      write_controller_config(e, dir->file("robot.yaml"));
      controller = controller_args(o, e, dir->file("topology.yaml"), dir->file("robot.yaml"));
    }
  } catch (const std::exception& ex) {
    err << "icub-sil sil: error: " << ex.what() << '\n';
    return 2;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
  // The timeout is wall time: it stretches with the clock.
  const std::int64_t t_start = monotonic_now_ns();
  const pid_t plant =
      spawn("/proc/self/exe", child_args(o, "sil-plant", fds[0], o.plant_csv_path, ""), fds[1]);
  const pid_t controller_pid = plant < 0 ? -1 : spawn(controller_exe, controller, fds[0]);
  if (fds[0] >= 0) {
    ::close(fds[0]);
    ::close(fds[1]);
  }
  if (plant < 0 || controller_pid < 0) {
    err << "icub-sil sil: error: fork failed: " << std::strerror(errno) << '\n';
    if (plant > 0) {
      ::kill(plant, SIGKILL);
      ::waitpid(plant, nullptr, 0);
    }
    remove_segments(o);
    return 2;
  }
  const Exits exits =
      wait_for_both(plant, controller_pid, t_start, o.timeout_s * o.time_scale, err);
  const int plant_status = exits.plant, controller_status = exits.controller;
  remove_segments(o);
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
