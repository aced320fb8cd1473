// hil/runtime/supervisor_link.hpp: what a supervisor publishes reaches the controller's side and
// back, across a fork (two processes, as in use); bad names and a missing supervisor are refused
// with the segment named; the requests are applied once each by the hook (through the SIL paced
// run, tests/hil/sil). A second supervisor or controller is refused while the first lives; a dead
// supervisor's segment is not attached to, and the next supervisor replaces it.
#include "hil/runtime/supervisor_link.hpp"

#include <stdexcept>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>
#include <sys/wait.h>

namespace icub::hil {
namespace {

std::string unique_name(const char* what) {
  return std::string("icub-test-") + what + "-" + std::to_string(::getpid());
}

TEST(SupervisorLink, GridRequestsAndStatusCrossProcesses) {
  const std::string name = unique_name("link");
  SupervisorSegment supervisor(name, true);
  EXPECT_EQ(supervisor.name(), "/" + name);
  EXPECT_EQ(supervisor.requests(), 0u);
  const pid_t child = ::fork();
  if (child == 0) {
    // The controller's side: attach, follow the grid, answer with a status.
    int code = 0;
    try {
      SupervisorSegment controller(name, false, 5.0);
      std::int64_t start = 0, period = 0;
      double t0 = 0.0;
      if (!controller.wait_grid(5.0, start, t0, period)) code = 10;
      if (start != 123'000'000 || period != 4'000'000 || t0 != 0.25) code = 11;
      while (controller.requests() != (kRequestOneFoot | kRequestStop)) {
      }
      if (controller.time() != 1.5) code = 12;
      ControllerStatus s;
      s.phase = 3;
      s.faults = 0x5;
      s.step_target_xy[1] = -0.3;
      s.cycles = 42;
      controller.publish_status(s);
      controller.set_controller_done();
    } catch (const std::exception&) {
      code = 13;
    }
    ::_exit(code);
  }
  supervisor.publish_grid(123'000'000, 0.25, 4'000'000);
  supervisor.publish_time(1.5);
  supervisor.request(kRequestOneFoot);
  supervisor.request(kRequestStop);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_TRUE(supervisor.controller_done());
  const ControllerStatus s = supervisor.status();
  EXPECT_EQ(s.phase, 3u);
  EXPECT_EQ(s.faults, 0x5u);
  EXPECT_EQ(s.step_target_xy[1], -0.3);
  EXPECT_EQ(s.cycles, 42);
}

TEST(SupervisorLink, NoGridYetTimesOut) {
  const std::string name = unique_name("nogrid");
  SupervisorSegment supervisor(name, true);
  SupervisorSegment controller(name, false, 1.0);
  std::int64_t start = 0, period = 0;
  double t0 = 0.0;
  EXPECT_FALSE(controller.wait_grid(0.05, start, t0, period));
}

TEST(SupervisorLink, BadNamesAndAMissingSupervisorAreNamed) {
  for (const std::string& bad : {std::string(), std::string("a/b"), std::string(201, 'x')}) {
    EXPECT_THROW(SupervisorSegment(bad, true), std::runtime_error) << bad;
  }
  const std::string name = unique_name("missing");
  try {
    SupervisorSegment controller(name, false, 0.05);
    FAIL() << "attached to a segment nobody created";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/" + name), std::string::npos) << e.what();
  }
}

TEST(SupervisorLink, ASecondSupervisorOrControllerIsRefused) {
  const std::string name = unique_name("second");
  SupervisorSegment supervisor(name, true);
  const std::string pid = std::to_string(::getpid());
  try {
    SupervisorSegment again(name, true);
    FAIL() << "a second supervisor took a live segment";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "/" + name + ": in use by its owner, pid " + pid +
                                         ", which is alive (another run of the same session?)");
  }
  {
    SupervisorSegment controller(name, false, 1.0);
    try {
      SupervisorSegment second(name, false, 1.0);
      FAIL() << "a second controller attached";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "/" + name + ": the controller (slot 0) is in use by pid " +
                                           pid + ", which is alive; a second one is refused");
    }
  }
  SupervisorSegment controller(name, false, 1.0);  // the first one gone: free again
}

TEST(SupervisorLink, ADeadSupervisorsSegmentIsReplacedNotFollowed) {
  const std::string name = unique_name("dead");
  const pid_t dead = ::fork();
  ASSERT_GE(dead, 0);
  if (dead == 0) {
    auto* s = new SupervisorSegment(name, true);  // never deleted: the segment stays
    s->publish_grid(1, 0.0, 1'000'000);
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(dead, &status, 0), dead);
  try {
    SupervisorSegment controller(name, false, 0.05);
    FAIL() << "attached to a dead supervisor's segment";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/" + name + ": its owner, pid " + std::to_string(dead) +
                                         ", has ended"),
              std::string::npos)
        << e.what();
  }
  SupervisorSegment supervisor(name, true);
  EXPECT_EQ(supervisor.reclaimed_from(), dead);
  SupervisorSegment controller(name, false, 1.0);
  std::int64_t start = 0, period = 0;
  double t0 = 0.0;
  EXPECT_FALSE(controller.wait_grid(0.01, start, t0, period)) << "the dead run's grid is gone";
}

}  // namespace
}  // namespace icub::hil
