// `icub-sil sil`: starts the plant and the controller processes (hil/sil/sil_modes.hpp): in
// modes 2 and 3 the controller is the icub-controller program, in mode 4 icub-sil's lockstep one.
#include <climits>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <ostream>
#include <pthread.h>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <vector>

#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <yaml-cpp/yaml.h>

#include "firmware_if/shm_segment.hpp"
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

// The child's pid, or -1 (errno set) when fork fails. The child: in a process group of its own
// (a terminal's Ctrl-C reaches this process only, which stops both in order), SIGTERM when this
// process dies (nothing left running should it be killed), the signal mask it had.
pid_t spawn(const std::string& exe, const std::vector<std::string>& args, int close_fd,
            const sigset_t& mask) {
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  ::setpgid(0, 0);
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (::getppid() != parent) ::_exit(127);  // the parent already gone
  ::pthread_sigmask(SIG_SETMASK, &mask, nullptr);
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
// policy (a SIL host is no real-time machine), a short hold without support; the rest the
// robot's defaults.
void write_controller_config(const PushExperiment& e, const std::string& path) {
  RobotConfig c = default_robot_config();
  c.controller = experiment_controller_config(e);
  c.startup.crane.enabled = false;
  c.runner.overrun.policy = OverrunPolicy::kLenient;
  // Held without support only once the plant is gone (it lets the boards idle otherwise):
  // nothing left to hold, so return soon.
  c.runner.exit_holding_after_s = 1.0;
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

// The session's shared memory segments (the supervisor link, the paced mode's buses) that a
// process killed before it could remove them left behind; a live run's (the same session
// started twice) are kept. Returns how many were removed.
int remove_segments(const SilOptions& o, std::ostream& err) noexcept {
  int removed = 0, in_use = 0, owner = 0;
  const auto remove = [&](const std::string& name) {
    int pid = 0;
    const firmware_if::ShmRemoval r = firmware_if::remove_if_dead(name, &pid);
    if (r == firmware_if::ShmRemoval::kRemoved) ++removed;
    if (r == firmware_if::ShmRemoval::kInUse) {
      ++in_use;
      owner = pid;
    }
  };
  try {
    std::string supervisor = "/";  // appended: GCC 12's -Wrestrict misfires on "/" + ...
    supervisor += sil_detail::supervisor_segment(o);
    remove(supervisor);
    if (o.mode == SilMode::kPaced) {
      for (const firmware_if::BusConfig& b : sil_detail::topology(o).buses) {
        remove(sil_detail::bus_segment(o, b));
      }
    }
  } catch (const std::exception&) {
    // A session or topology the children refused: they created no segment.
  }
  if (in_use > 0) {
    err << "icub-sil sil: " << in_use << " segment(s) of session " << o.session
        << " in use by a live run (pid " << owner << "): left in place\n";
  }
  return removed;
}

std::string signal_name(int sig) {
  const char* abbrev = ::sigabbrev_np(sig);
  return abbrev != nullptr ? std::string("SIG") + abbrev : "signal " + std::to_string(sig);
}

// "exited with status 2", "was killed by SIGKILL".
std::string how_ended(int status) {
  if (WIFSIGNALED(status)) return "was killed by " + signal_name(WTERMSIG(status));
  return "exited with status " + std::to_string(WEXITSTATUS(status));
}

int exit_code(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

// One of the two processes.
struct Child {
  const char* name;  // "the plant", "the controller"
  pid_t pid = -1;
  bool running = true;
  int status = 0;  // waitpid's, once reaped
  std::int64_t ended_ns = 0;
  bool term_sent = false, kill_sent = false;
  std::string who() const { return std::string(name) + " (pid " + std::to_string(pid) + ")"; }
};

// The supervision's waits, wall time (stretched with the clock, --time-scale).
constexpr std::int64_t kFollowNs = 2'000'000'000;       // one ended by itself: the other follows
constexpr std::int64_t kPlantAfterNs = 500'000'000;     // a stop: the plant after the controller
constexpr std::int64_t kPlantLatestNs = 2'000'000'000;  // ... or this long into the stop
constexpr std::int64_t kKillAfterNs = 5'000'000'000;    // a stop: SIGKILL to what is left
constexpr std::int64_t kPollNs = 20'000'000;

// Waits for both processes and reaps them, stopping them when asked (SIGINT, SIGTERM, SIGHUP to
// this process), past the timeout, or when one has died. A stop sends SIGTERM to the controller
// (its safe stop; the plant, still running, judges it and lets it idle the boards), then to the
// plant once the controller has ended (or 2 s into the stop), and SIGKILL to whatever is left
// 5 s into it (times the time scale); a second signal sends SIGKILL at once. The signals are
// blocked and taken with sigtimedwait: no handler, no flag to miss.
class Supervision {
 public:
  enum class Cause { kNone, kSignal, kTimeout, kChildDied };

  Supervision(Child& plant, Child& controller, std::int64_t deadline_ns, double timeout_s,
              double time_scale, std::ostream& err)
      : plant_(plant),
        controller_(controller),
        deadline_ns_(deadline_ns),
        timeout_s_(timeout_s),
        scale_(time_scale),
        err_(err) {}

  void run(const sigset_t& signals) {
    while (plant_.running || controller_.running) {
      const std::int64_t now = monotonic_now_ns();
      reap(plant_, controller_, now);
      reap(controller_, plant_, now);
      if (!plant_.running && !controller_.running) break;
      if (stop_ns_ < 0) watch(now);
      if (stop_ns_ >= 0) step_stop(now);
      timespec ts{0, kPollNs};
      siginfo_t info{};
      const int sig = ::sigtimedwait(&signals, &info, &ts);
      if (sig == SIGINT || sig == SIGTERM || sig == SIGHUP) on_signal(sig, monotonic_now_ns());
    }
  }

  Cause cause() const noexcept { return cause_; }
  int signal() const noexcept { return signal_; }

 private:
  void reap(Child& c, Child& other, std::int64_t now) {
    if (!c.running) return;
    int st = 0;
    const pid_t p = ::waitpid(c.pid, &st, WNOHANG);
    if (p != c.pid) return;
    c.running = false;
    c.status = st;
    c.ended_ns = now;
    if (stop_ns_ >= 0 || !other.running) return;
    // Killed (by anyone but this process) or an error (status 2 and above): the other stops now.
    // Exit 0 or 1 is a run's end: the other gets kFollowNs to notice and end by itself.
    if (WIFSIGNALED(st) || WEXITSTATUS(st) >= 2) {
      cause_ = Cause::kChildDied;
      begin_stop(now, c.who() + " " + how_ended(st) + ": stopping " + other.name);
    }
  }

  void watch(std::int64_t now) {
    const Child* gone = !plant_.running ? &plant_ : !controller_.running ? &controller_ : nullptr;
    if (gone != nullptr && now - gone->ended_ns > wall(kFollowNs)) {
      const Child& left = gone == &plant_ ? controller_ : plant_;
      std::ostringstream why;
      why << left.who() << " still runs " << 1e-9 * static_cast<double>(wall(kFollowNs))
          << " s after " << gone->name << ' ' << how_ended(gone->status) << ": stopping it";
      begin_stop(now, why.str());
    } else if (now > deadline_ns_) {
      cause_ = Cause::kTimeout;
      std::ostringstream why;
      why << "timeout after " << timeout_s_ << " s: stopping both processes";
      begin_stop(now, why.str());
    }
  }

  void on_signal(int sig, std::int64_t now) {
    if (stop_ns_ < 0) {
      cause_ = Cause::kSignal;
      signal_ = sig;
      begin_stop(now, signal_name(sig) +
                          ": stopping the controller (SIGTERM: its safe stop), "
                          "then the plant");
      step_stop(now);
      return;
    }
    err_ << "icub-sil sil: " << signal_name(sig) << " again: SIGKILL to what is left\n";
    if (cause_ == Cause::kNone) {
      cause_ = Cause::kSignal;
      signal_ = sig;
    }
    for (Child* c : {&controller_, &plant_}) kill_now(*c);
  }

  void begin_stop(std::int64_t now, const std::string& why) {
    stop_ns_ = now;
    err_ << "icub-sil sil: " << why << '\n' << std::flush;
  }

  void step_stop(std::int64_t now) {
    if (controller_.running && !controller_.term_sent) terminate(controller_);
    const bool controller_gone =
        !controller_.running &&
        (cause_ == Cause::kChildDied || now - controller_.ended_ns >= wall(kPlantAfterNs));
    if (plant_.running && !plant_.term_sent &&
        (controller_gone || now - stop_ns_ >= wall(kPlantLatestNs))) {
      terminate(plant_);
    }
    if (now - stop_ns_ < wall(kKillAfterNs)) return;
    for (Child* c : {&controller_, &plant_}) {
      if (c->running && !c->kill_sent) {
        err_ << "icub-sil sil: " << c->who() << " did not exit within "
             << 1e-9 * static_cast<double>(wall(kKillAfterNs)) << " s of the stop: SIGKILL\n";
        kill_now(*c);
      }
    }
  }

  std::int64_t wall(std::int64_t ns) const {
    return static_cast<std::int64_t>(static_cast<double>(ns) * scale_);
  }
  static void terminate(Child& c) {
    ::kill(c.pid, SIGTERM);
    c.term_sent = true;
  }
  static void kill_now(Child& c) {
    if (!c.running || c.kill_sent) return;
    ::kill(c.pid, SIGKILL);
    c.kill_sent = true;
  }

  Child& plant_;
  Child& controller_;
  std::int64_t deadline_ns_;
  double timeout_s_;
  double scale_;
  std::ostream& err_;
  std::int64_t stop_ns_ = -1;  // when the stop began (-1: none)
  Cause cause_ = Cause::kNone;
  int signal_ = 0;
};

// The signals the supervision takes (blocked from the start: none arrives unseen), unblocked
// again on return; the children get the mask this process had.
class BlockedSignals {
 public:
  BlockedSignals() {
    sigemptyset(&set_);
    for (const int s : {SIGINT, SIGTERM, SIGHUP, SIGCHLD}) sigaddset(&set_, s);
    ::pthread_sigmask(SIG_BLOCK, &set_, &old_);
  }
  ~BlockedSignals() { ::pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
  BlockedSignals(const BlockedSignals&) = delete;
  BlockedSignals& operator=(const BlockedSignals&) = delete;
  const sigset_t& set() const noexcept { return set_; }
  const sigset_t& old() const noexcept { return old_; }

 private:
  sigset_t set_{}, old_{};
};

// The run's end: how each process ended, the segments removed, the verdict line; the exit
// status (sil_modes.hpp).
int report_end(const Supervision& sup, const Child& plant, const Child& controller, int removed,
               std::int64_t t_start, std::ostream& out, std::ostream& err) {
  const bool killed = WIFSIGNALED(plant.status) || WIFSIGNALED(controller.status);
  if (killed || sup.cause() != Supervision::Cause::kNone) {
    err << "icub-sil sil: " << plant.who() << ' ' << how_ended(plant.status) << ", "
        << controller.who() << ' ' << how_ended(controller.status) << '\n';
  }
  if (removed > 0) {
    err << "icub-sil sil: removed " << removed
        << " shared memory segment(s) the processes left behind\n";
  }
  if (sup.cause() == Supervision::Cause::kSignal) {
    err << "icub-sil sil: stopped by " << signal_name(sup.signal()) << '\n';
  }
  const int plant_status = exit_code(plant.status);
  const int controller_status = exit_code(controller.status);
  const double wall = 1e-9 * static_cast<double>(monotonic_now_ns() - t_start);
  const bool recovered = plant_status == 0;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "icub-sil sil: plant exit %d, controller exit %d, %.1f s wall; recovered: %s\n",
                plant_status, controller_status, wall, recovered ? "yes" : "NO");
  out << buf << std::flush;
  switch (sup.cause()) {
    case Supervision::Cause::kSignal:
      return 128 + sup.signal();
    case Supervision::Cause::kTimeout:
    case Supervision::Cause::kChildDied:
      return 3;
    case Supervision::Cause::kNone:
      break;
  }
  return recovered && controller_status == 0 ? 0 : 1;
}

// The controller's program and arguments (modes 2 and 3: icub-controller, on a topology and a
// configuration written for it into dir); throws std::runtime_error.
std::vector<std::string> controller_command(const SilOptions& o, int fd, std::string& exe,
                                            std::unique_ptr<RunDirectory>& dir) {
  if (o.mode == SilMode::kLockstep) {
    exe = "/proc/self/exe";
    return child_args(o, "sil-controller", fd, o.csv_path, o.candump_path);
  }
  exe = controller_program();
  dir = std::make_unique<RunDirectory>(o.session);
  const PushExperiment e = sil_detail::experiment(o);
  write_controller_topology(o, dir->file("topology.yaml"));
  write_controller_config(e, dir->file("robot.yaml"));
  return controller_args(o, e, dir->file("topology.yaml"), dir->file("robot.yaml"));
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
  if (!(std::isfinite(o.timeout_s) && o.timeout_s > 0.0 && o.timeout_s <= 1e6)) {
    err << "icub-sil sil: error: --timeout " << o.timeout_s
        << ": expected a finite number of seconds, > 0 and at most 1000000\n";
    return 2;
  }
  const BlockedSignals signals;  // from here on a signal waits for the supervision
  int fds[2] = {-1, -1};
  if (o.mode == SilMode::kLockstep && ::socketpair(AF_UNIX, SOCK_STREAM, 0, fds) != 0) {
    err << "icub-sil sil: socketpair failed: " << std::strerror(errno) << '\n';
    return 2;
  }
  const auto close_pair = [&fds] {
    for (int& fd : fds) {
      if (fd >= 0) ::close(fd);
      fd = -1;
    }
  };
  out << "icub-sil sil: SIL mode "
      << (o.mode == SilMode::kPaced  ? "2 (paced, cross-process virtual buses)"
          : o.mode == SilMode::kVcan ? "3 (paced, SocketCAN vcan)"
                                     : "4 (lockstep, SocketCAN vcan)")
      << ", session " << o.session << '\n'
      << std::flush;
  std::string controller_exe;
  std::vector<std::string> controller_argv;
  std::unique_ptr<RunDirectory> dir;
  try {
    controller_argv = controller_command(o, fds[1], controller_exe, dir);
  } catch (const std::exception& ex) {
    err << "icub-sil sil: error: " << ex.what() << '\n';
    close_pair();
    return 2;
  }
  // The timeout is wall time: it stretches with the clock.
  const std::int64_t t_start = monotonic_now_ns();
  Child plant{"the plant"}, controller{"the controller"};
  plant.pid = spawn("/proc/self/exe", child_args(o, "sil-plant", fds[0], o.plant_csv_path, ""),
                    fds[1], signals.old());
  if (plant.pid > 0) controller.pid = spawn(controller_exe, controller_argv, fds[0], signals.old());
  close_pair();
  if (plant.pid < 0 || controller.pid < 0) {
    err << "icub-sil sil: error: fork failed: " << std::strerror(errno) << '\n';
    if (plant.pid > 0) {
      ::kill(plant.pid, SIGKILL);
      ::waitpid(plant.pid, nullptr, 0);
    }
    (void)remove_segments(o, err);
    return 2;
  }
  const double timeout_s = o.timeout_s * o.time_scale;
  Supervision sup(plant, controller, t_start + static_cast<std::int64_t>(timeout_s * 1e9),
                  timeout_s, o.time_scale, err);
  sup.run(signals.set());
  const int removed = remove_segments(o, err);
  return report_end(sup, plant, controller, removed, t_start, out, err);
}

}  // namespace icub::hil
