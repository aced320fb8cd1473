// hil/runtime/stop_signal.hpp: a SIGTERM sets the flag and names itself; the first signal is the
// one kept; in forked children (so that this process survives): a second signal of the same kind
// kills with that signal, one of the other kind does not, installing again re-arms, and a
// signal sent by another process is seen by a polling loop.
#include "hil/runtime/stop_signal.hpp"

#include <chrono>
#include <signal.h>
#include <thread>
#include <unistd.h>

#include <gtest/gtest.h>
#include <sys/wait.h>

namespace icub::hil {
namespace {

// Runs body in a child process and returns its wait status.
template <class Body>
int in_child(Body body) {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(body());
  int status = 0;
  ::waitpid(child, &status, 0);
  return status;
}

TEST(StopSignal, RaiseSetsTheFlagAndTheFirstSignalIsKept) {
  reset_stop_request();
  install_stop_handlers();
  EXPECT_FALSE(stop_requested());
  EXPECT_EQ(stop_signal(), 0);
  ::raise(SIGTERM);  // handled: the process goes on
  EXPECT_TRUE(stop_requested());
  EXPECT_EQ(stop_signal(), SIGTERM);
  ::raise(SIGINT);  // the other kind: still handled, the first one is kept
  EXPECT_EQ(stop_signal(), SIGTERM);
  reset_stop_request();
  EXPECT_FALSE(stop_requested());
  EXPECT_EQ(stop_signal(), 0);
  // Both handlers have run once: their default actions are back (SA_RESETHAND).
  struct sigaction now {};
  ASSERT_EQ(::sigaction(SIGTERM, nullptr, &now), 0);
  EXPECT_EQ(now.sa_handler, SIG_DFL);
  ASSERT_EQ(::sigaction(SIGINT, nullptr, &now), 0);
  EXPECT_EQ(now.sa_handler, SIG_DFL);
}

TEST(StopSignal, ASecondSignalOfTheSameKindKills) {
  for (const int sig : {SIGINT, SIGTERM}) {
    const int other = sig == SIGINT ? SIGTERM : SIGINT;
    const int status = in_child([sig, other] {
      install_stop_handlers();
      ::raise(sig);
      if (!stop_requested() || stop_signal() != sig) return 2;
      ::raise(other);  // first of its kind: handled
      if (stop_signal() != sig) return 3;
      ::raise(sig);  // second of its kind: the default action
      return 4;      // still alive
    });
    ASSERT_TRUE(WIFSIGNALED(status))
        << "signal " << sig << ": exit status " << (WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    EXPECT_EQ(WTERMSIG(status), sig);
  }
}

TEST(StopSignal, InstallingAgainRearms) {
  const int status = in_child([] {
    install_stop_handlers();
    ::raise(SIGTERM);
    reset_stop_request();
    install_stop_handlers();
    ::raise(SIGTERM);  // handled again, not fatal
    return stop_signal() == SIGTERM ? 0 : 5;
  });
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST(StopSignal, ASignalFromAnotherProcessReachesAPollingLoop) {
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(ready[0]);
    install_stop_handlers();
    const char go = 'r';
    if (::write(ready[1], &go, 1) != 1) ::_exit(6);
    // The loop's shape: poll once per "tick"; give up (exit 7) after 60 s.
    for (int tick = 0; tick < 60000 && !stop_requested(); ++tick) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ::_exit(stop_signal() == SIGTERM ? 0 : 7);
  }
  ::close(ready[1]);
  char go = 0;
  ASSERT_EQ(::read(ready[0], &go, 1), 1);
  ::close(ready[0]);
  ASSERT_EQ(::kill(child, SIGTERM), 0);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
}  // namespace icub::hil
