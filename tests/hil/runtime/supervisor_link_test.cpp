// hil/runtime/supervisor_link.hpp: what a supervisor publishes reaches the controller's side and
// back, across a fork (two processes, as in use); bad names and a missing supervisor are refused
// with the segment named; the requests are applied once each by the hook (through the SIL paced
// run, tests/hil/sil).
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

}  // namespace
}  // namespace icub::hil
