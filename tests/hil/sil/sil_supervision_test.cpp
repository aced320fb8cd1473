// `icub-sil sil` supervising its two processes (hil/sil/sil_modes.hpp), in SIL mode 2 (paced, the
// buses in shared memory), short runs: SIGTERM to it stops and reaps both, the controller's stop
// its safe stop; the timeout sends SIGTERM first; a child killed stops the other; a ring head
// written from outside ends the run with an error within seconds; a second run of a live
// session is refused and leaves the first alone; a killed run's segments are reclaimed by the
// next run of the session. After each, no process and no segment of the session is left.
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "firmware_if/shared_bus.hpp"
#include "firmware_if/shm_segment.hpp"

namespace {

using Clock = std::chrono::steady_clock;

std::string session(const char* what) {
  return std::string("icub-test-sup-") + what + "-" + std::to_string(::getpid());
}

struct SilRun {
  pid_t pid = -1;
  std::string out_path;
};

// icub-sil SUBCOMMAND --mode paced --session S, its output in a file.
SilRun start(const std::string& s, const std::vector<std::string>& extra,
             const char* subcommand = "sil") {
  SilRun r;
  static int runs = 0;
  r.out_path = ::testing::TempDir() + s + "-" + subcommand + "-" + std::to_string(++runs) + ".out";
  std::vector<std::string> args = {ICUB_SIL_PATH,   subcommand, "--mode", "paced", "--session", s,
                                   "--start-delay", "0.2",      "--quiet"};
  args.insert(args.end(), extra.begin(), extra.end());
  r.pid = ::fork();
  if (r.pid == 0) {
    const int fd = ::open(r.out_path.c_str(), O_CREAT | O_TRUNC | O_WRONLY, 0600);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return r;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string output(const SilRun& r) { return slurp(r.out_path); }

bool wait_for(const std::function<bool()>& done, double timeout_s) {
  const auto until = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done()) {
    if (Clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

// The exit status once it has exited (SIGKILL and -1 past the timeout).
int wait_exit(pid_t pid, double timeout_s) {
  int status = -1;
  if (!wait_for([&] { return ::waitpid(pid, &status, WNOHANG) == pid; }, timeout_s)) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    return -1;
  }
  return status;
}

int segments(const std::string& s) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator("/dev/shm")) {
    n += e.path().filename().string().rfind(s + "-", 0) == 0 ? 1 : 0;
  }
  return n;
}

// The controller holds its slot of the supervisor link (it is past its set-up).
bool controller_attached(const std::string& s) {
  const int fd = ::open(("/dev/shm/" + s + "-supervisor").c_str(), O_RDONLY);
  if (fd < 0) return false;
  std::int32_t pid = 0;
  const ssize_t n = ::pread(fd, &pid, sizeof pid, offsetof(icub::firmware_if::ShmHeader, slot_pid));
  ::close(fd);
  return n == static_cast<ssize_t>(sizeof pid) && pid != 0;
}

std::string cmdline(pid_t pid) {
  std::string s = slurp("/proc/" + std::to_string(pid) + "/cmdline");
  std::replace(s.begin(), s.end(), '\0', ' ');
  return s;
}

// The plant and the controller of a run.
struct Children {
  pid_t plant = -1, controller = -1;
};
Children children(pid_t parent) {
  Children c;
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string stat = slurp(e.path() / "stat");
    const std::size_t close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 2));
    char state = 0;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid != parent) continue;
    const pid_t pid = std::stoi(name);
    (cmdline(pid).find("sil-plant") != std::string::npos ? c.plant : c.controller) = pid;
  }
  return c;
}

bool gone(pid_t pid) { return ::kill(pid, 0) != 0 && errno == ESRCH; }

// The parent exited with `code`, both children are gone and no segment of session s is left.
void expect_all_stopped(int status, int code, const Children& c, const std::string& s,
                        const std::string& out) {
  ASSERT_TRUE(WIFEXITED(status)) << out;
  EXPECT_EQ(WEXITSTATUS(status), code) << out;
  EXPECT_TRUE(gone(c.plant));
  EXPECT_TRUE(gone(c.controller));
  EXPECT_EQ(segments(s), 0);
}

// A run under way: both processes started, the controller attached and cycling.
Children under_way(const SilRun& r, const std::string& s) {
  EXPECT_TRUE(wait_for([&] { return controller_attached(s); }, 30.0)) << output(r);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const Children c = children(r.pid);
  EXPECT_GT(c.plant, 0);
  EXPECT_GT(c.controller, 0);
  EXPECT_EQ(segments(s), 10) << "the supervisor link and the nine buses";
  return c;
}

bool has(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

TEST(SilSupervision, SigtermToTheParentStopsAndReapsBoth) {
  const std::string s = session("term");
  const SilRun r = start(s, {"--max-duration", "30"});
  const Children c = under_way(r, s);
  const auto t0 = Clock::now();
  ASSERT_EQ(::kill(r.pid, SIGTERM), 0);
  const int status = wait_exit(r.pid, 20.0);
  const double took_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const std::string out = output(r);
  ASSERT_NO_FATAL_FAILURE(expect_all_stopped(status, 128 + SIGTERM, c, s, out));
  EXPECT_TRUE(has(out, "icub-sil sil: SIGTERM: stopping the controller")) << out;
  EXPECT_TRUE(has(out, "stop cause requested (signal 15)")) << "the controller's safe stop\n"
                                                            << out;
  EXPECT_TRUE(has(out, "icub-sil sil: stopped by SIGTERM")) << out;
  EXPECT_FALSE(has(out, "SIGKILL")) << out;
  EXPECT_LT(took_s, 5.0) << out;
  std::printf("SIGTERM to both reaped: %.2f s\n", took_s);
}

TEST(SilSupervision, TheTimeoutSendsSigtermFirst) {
  const std::string s = session("timeout");
  const SilRun r = start(s, {"--max-duration", "30", "--timeout", "4"});
  const int status = wait_exit(r.pid, 30.0);
  const std::string out = output(r);
  ASSERT_TRUE(WIFEXITED(status)) << out;
  EXPECT_EQ(WEXITSTATUS(status), 3) << out;
  EXPECT_EQ(segments(s), 0);
  EXPECT_TRUE(has(out, "icub-sil sil: timeout after 4 s: stopping both processes")) << out;
  EXPECT_TRUE(has(out, "stop cause requested (signal 15)")) << out;
  EXPECT_FALSE(has(out, "SIGKILL")) << out;
}

TEST(SilSupervision, AKilledChildStopsTheOther) {
  for (const bool kill_plant : {false, true}) {
    const std::string s = session(kill_plant ? "killplant" : "killcontroller");
    const SilRun r = start(s, {"--max-duration", "30"});
    const Children c = under_way(r, s);
    const pid_t victim = kill_plant ? c.plant : c.controller;
    ASSERT_EQ(::kill(victim, SIGKILL), 0);
    const int status = wait_exit(r.pid, 20.0);
    const std::string out = output(r);
    ASSERT_NO_FATAL_FAILURE(expect_all_stopped(status, 3, c, s, out));
    const std::string died = std::string(kill_plant ? "the plant" : "the controller") + " (pid " +
                             std::to_string(victim) + ") was killed by SIGKILL";
    EXPECT_TRUE(has(out, "icub-sil sil: " + died + ": stopping")) << out;
    if (kill_plant) {
      EXPECT_TRUE(has(out, "icub-sil sil: removed 10 shared memory segment(s)")) << out;
    }
  }
}

TEST(SilSupervision, ARingHeadWrittenFromOutsideEndsTheRun) {
  const std::string s = session("corrupt");
  const SilRun r = start(s, {"--max-duration", "30"});
  const Children c = under_way(r, s);
  // The controller's send ring on the torso bus: its head 2^62 frames ahead.
  const int fd = ::open(("/dev/shm/" + s + "-torso").c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  const std::uint64_t head = std::uint64_t{1} << 62;
  const auto t0 = Clock::now();
  ASSERT_EQ(::pwrite(fd, &head, sizeof head,
                     static_cast<off_t>(icub::firmware_if::shared_bus_head_offset(0, true))),
            static_cast<ssize_t>(sizeof head));
  ::close(fd);
  const int status = wait_exit(r.pid, 20.0);
  const double took_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const std::string out = output(r);
  ASSERT_NO_FATAL_FAILURE(expect_all_stopped(status, 3, c, s, out));
  EXPECT_TRUE(has(out, "[sil-plant] error: a shared bus is corrupt, the run stops: /" + s +
                           "-torso: the ring from remote node 'host': the other side's index " +
                           std::to_string(head)))
      << out;
  EXPECT_LT(took_s, 10.0) << out;
  std::printf("corrupt head to the run's end: %.2f s\n", took_s);
}

TEST(SilSupervision, ASecondRunOfALiveSessionIsRefused) {
  const std::string s = session("twice");
  const SilRun first = start(s, {"--max-duration", "30"});
  const Children c = under_way(first, s);
  const SilRun second = start(s, {"--max-duration", "30"});
  const int second_status = wait_exit(second.pid, 20.0);
  const std::string out2 = output(second);
  ASSERT_TRUE(WIFEXITED(second_status)) << out2;
  EXPECT_NE(WEXITSTATUS(second_status), 0) << out2;
  EXPECT_TRUE(has(out2, "/" + s + "-supervisor: in use by its owner, pid " +
                            std::to_string(c.plant) + ", which is alive"))
      << out2;
  // The first run is left alone: its processes and segments.
  EXPECT_FALSE(gone(c.plant));
  EXPECT_FALSE(gone(c.controller));
  EXPECT_EQ(segments(s), 10);
  ASSERT_EQ(::kill(first.pid, SIGTERM), 0);
  const int status = wait_exit(first.pid, 20.0);
  ASSERT_TRUE(WIFEXITED(status)) << output(first);
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM) << output(first);
  EXPECT_EQ(segments(s), 0);
}

TEST(SilSupervision, AKilledRunsSegmentsAreReclaimedByTheNext) {
  const std::string s = session("stale");
  // A plant killed outright (no parent to clean up after it): its ten segments stay.
  const SilRun plant = start(s, {"--max-duration", "30"}, "sil-plant");
  ASSERT_TRUE(wait_for([&] { return segments(s) == 10; }, 30.0)) << output(plant);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_EQ(::kill(plant.pid, SIGKILL), 0);
  ASSERT_TRUE(WIFSIGNALED(wait_exit(plant.pid, 10.0)));
  ASSERT_EQ(segments(s), 10);
  const SilRun r = start(s, {"--max-duration", "0.3"});
  const int status = wait_exit(r.pid, 30.0);
  const std::string out = output(r);
  ASSERT_TRUE(WIFEXITED(status)) << out;
  EXPECT_EQ(WEXITSTATUS(status), 1) << "ended by itself, no push in 0.3 s\n" << out;
  EXPECT_TRUE(has(out, "[sil-plant] reclaimed 10 shared memory segment(s) of session " + s +
                           " left behind by an ended run (pid " + std::to_string(plant.pid) + ")"))
      << out;
  EXPECT_TRUE(has(out, "controller exit 0")) << out;
  EXPECT_EQ(segments(s), 0);
}

TEST(SilSupervision, TheTimeoutMustBeFiniteAndPositive) {
  for (const char* bad : {"--timeout=0", "--timeout=-1", "--timeout=inf", "--timeout=nan"}) {
    const std::string s = session("badtimeout");
    const SilRun r = start(s, {bad});
    const int status = wait_exit(r.pid, 10.0);
    const std::string out = output(r);
    ASSERT_TRUE(WIFEXITED(status)) << out;
    EXPECT_EQ(WEXITSTATUS(status), 105) << bad << '\n' << out;  // CLI11's validation error
    EXPECT_TRUE(has(out, "--timeout: expected a number in (0, 1000000] s, got '")) << bad << '\n'
                                                                                   << out;
    EXPECT_EQ(segments(s), 0);
  }
}

}  // namespace
