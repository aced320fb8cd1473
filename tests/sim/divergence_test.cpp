// A simulation whose state leaves physics stops there and says so: the simulator's divergence
// check (non-finite, speed, penetration) and the sim command's error.
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "hil/experiments/sim_command.hpp"
#include "sim/scenario.hpp"
#include "sim/simulator.hpp"

namespace icub::sim {
namespace {

// Runs up to `periods` controller periods; the simulator is left as it ended.
Divergence run(ScenarioRunner& runner, int periods) {
  for (int n = 0; n < periods; ++n) runner.step();
  return runner.simulator().divergence();
}

TEST(Divergence, TheShippedContactStaysPhysical) {
  ScenarioRunner runner(parse_scenario("duration_s: 1\n", "stand.yaml"));
  EXPECT_EQ(run(runner, 1000), Divergence::kNone);
  EXPECT_LT(runner.simulator().diverged_at_s(), 0.0);
}

TEST(Divergence, AnUnstableContactStopsTheSimulationAtTheFirstBadSubStep) {
  // Explicit integration of a 1e9 N/m contact at 1 ms: unstable within a few steps.
  ScenarioRunner runner(parse_scenario(
      "sim:\n  substeps: 1\n  contact: {normal_stiffness_Npm: 1.0e9, normal_damping_Nspm: 1.0e7}\n",
      "stiff.yaml"));
  const Divergence d = run(runner, 100);
  ASSERT_NE(d, Divergence::kNone);
  const double at = runner.simulator().diverged_at_s();
  EXPECT_GT(at, 0.0);
  EXPECT_LT(at, 0.1);
  // Frozen where it left physics: no further time, the bad state kept for the report.
  EXPECT_EQ(runner.simulator().state().time_s, at);
  EXPECT_EQ(run(runner, 10), d);
  EXPECT_EQ(runner.simulator().state().time_s, at);
}

TEST(Divergence, AContactThatGivesWayIsPenetration) {
  ScenarioRunner runner(
      parse_scenario("sim:\n  contact: {normal_stiffness_Npm: 100}\n", "soft.yaml"));
  EXPECT_EQ(run(runner, 100), Divergence::kPenetration);
}

TEST(Divergence, TheSimCommandReportsItAndExitsNonZero) {
  const std::string path = ::testing::TempDir() + "/diverging.yaml";
  {
    std::ofstream f(path);
    f << "duration_s: 2\nsim:\n  substeps: 1\n  contact: {normal_stiffness_Npm: 1.0e9, "
         "normal_damping_Nspm: 1.0e7}\n";
  }
  hil::SimCommandOptions o;
  o.scenario_path = path;
  o.progress = false;
  std::ostringstream out, err;
  EXPECT_EQ(hil::sim_command(o, out, err), 1);
  EXPECT_NE(err.str().find(path + ": the simulation diverged at t = "), std::string::npos)
      << err.str();
  EXPECT_EQ(out.str().find("fall detected"), std::string::npos) << "no summary: " << out.str();
}

}  // namespace
}  // namespace icub::sim
