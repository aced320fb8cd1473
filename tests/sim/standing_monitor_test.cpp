// The standing monitor (sim/standing.hpp): each condition alone turns "standing" off (a
// non-finite state, each fall reason, a foot touching unloaded, no foot loaded, the CoM moving,
// too short a watch); one foot alone with the other clear of the ground stands; the speed window
// is the whole last second, both ends; and the posture hold of sim/scenarios/standing.yaml stands
// on two feet once the monitor has watched for a second.
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "sim/scenario.hpp"
#include "sim/standing.hpp"

namespace icub::sim {
namespace {

constexpr double kPeriod = 0.001;

StandingSample good(double t_s) {
  StandingSample x;
  x.time_s = t_s;
  x.weight_N = 300.0;
  x.foot_load_N = {150.0, 150.0};
  x.foot_touching = {true, true};
  x.com_speed_mps = 0.001;
  return x;
}

// Feeds good samples from one period to t_end_s (inclusive) and returns the last status.
StandingStatus feed_good(StandingMonitor& m, double t_end_s) {
  StandingStatus s;
  for (int k = 1; k * kPeriod <= t_end_s + 1e-12; ++k) s = m.update(good(k * kPeriod));
  return s;
}

TEST(StandingMonitor, StandsOnceItHasWatchedForTheWholeWindow) {
  StandingMonitor m;
  // First sample at 1 ms: the window is covered from 1.001 s on.
  StandingStatus s = feed_good(m, 1.0);
  EXPECT_FALSE(s.standing);
  EXPECT_EQ(s.why_not, kNotStandingTooShort);
  s = m.update(good(1.001));
  EXPECT_TRUE(s.standing) << describe_standing(s);
  EXPECT_EQ(s.why_not, 0u);
  EXPECT_EQ(s.support, StandingSupport::kTwoFeet);
  EXPECT_DOUBLE_EQ(s.standing_since_s, 1.001);
  EXPECT_NEAR(s.foot_load_fraction[0], 0.5, 1e-12);
  EXPECT_NE(describe_standing(s).find("standing on two feet since 1.001 s"), std::string::npos)
      << describe_standing(s);
}

TEST(StandingMonitor, EachConditionAloneStopsStanding) {
  struct Case {
    const char* what;
    void (*spoil)(StandingSample&);
    std::uint32_t bit;
  };
  const Case cases[] = {
      {"diverged", [](StandingSample& x) { x.finite = false; }, kNotStandingDiverged},
      {"base low",
       [](StandingSample& x) {
         x.fall.fallen = true;
         x.fall.reason = FallReason::kBaseLow;
       },
       kNotStandingBaseLow},
      {"base tilted",
       [](StandingSample& x) {
         x.fall.fallen = true;
         x.fall.reason = FallReason::kBaseTilted;
       },
       kNotStandingBaseTilted},
      {"a link touching",
       [](StandingSample& x) {
         x.fall.fallen = true;
         x.fall.reason = FallReason::kLinkTouching;
       },
       kNotStandingLinkTouching},
      {"the right foot touching with 9% of the weight",
       [](StandingSample& x) {
         x.foot_load_N = {273.0, 27.0};
       },
       kNotStandingFootUnloaded},
      {"the left foot touching, carrying nothing",
       [](StandingSample& x) {
         x.foot_load_N = {0.0, 300.0};
       },
       kNotStandingFootUnloaded},
      {"neither foot loaded (9% each)",
       [](StandingSample& x) {
         x.foot_load_N = {27.0, 27.0};
       },
       kNotStandingNoSupport},
      {"the CoM at 5 mm/s (the limit is strict)",
       [](StandingSample& x) { x.com_speed_mps = 0.005; }, kNotStandingMoving},
      {"a non-finite CoM speed", [](StandingSample& x) { x.com_speed_mps = std::numeric_limits<double>::quiet_NaN(); },
       kNotStandingMoving},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    StandingMonitor m;
    ASSERT_TRUE(feed_good(m, 1.5).standing);
    StandingSample x = good(1.501);
    c.spoil(x);
    const StandingStatus& s = m.update(x);
    EXPECT_FALSE(s.standing);
    EXPECT_EQ(s.why_not, c.bit) << standing_why_not_names(s.why_not);
    EXPECT_LT(s.standing_since_s, 0.0);
    EXPECT_NE(describe_standing(s).find("not standing: "), std::string::npos);
  }
}

TEST(StandingMonitor, OneFootAloneStandsWhenTheOtherIsClearOfTheGround) {
  StandingMonitor m;
  StandingSample x = good(0.0);
  for (int k = 1; k <= 1100; ++k) {
    x = good(k * kPeriod);
    x.foot_load_N = {300.0, 0.0};
    x.foot_touching = {true, false};
    m.update(x);
  }
  EXPECT_TRUE(m.status().standing) << describe_standing(m.status());
  EXPECT_EQ(m.status().support, StandingSupport::kLeftFoot);
  // The same loads with the right foot touching: neither loaded nor lifted.
  x.time_s += kPeriod;
  x.foot_touching = {true, true};
  EXPECT_EQ(m.update(x).why_not, kNotStandingFootUnloaded);
  // On the right foot alone, exactly 10% of the weight is loaded enough.
  StandingMonitor r;
  for (int k = 1; k <= 1100; ++k) {
    x = good(k * kPeriod);
    x.foot_load_N = {0.0, 30.0};
    x.foot_touching = {false, true};
    r.update(x);
  }
  EXPECT_TRUE(r.status().standing) << describe_standing(r.status());
  EXPECT_EQ(r.status().support, StandingSupport::kRightFoot);
}

// One sample at the limit at t1 keeps the monitor from standing through t1 + 1 s (the whole last
// second includes its first instant) and no longer; the window's maximum is reported.
TEST(StandingMonitor, TheSpeedWindowIsTheWholeLastSecond) {
  StandingMonitor m;
  ASSERT_TRUE(feed_good(m, 2.0).standing);
  StandingSample fast = good(2.001);
  fast.com_speed_mps = 0.006;
  EXPECT_EQ(m.update(fast).why_not, kNotStandingMoving);
  StandingStatus s;
  for (int k = 2002; k <= 3001; ++k) {
    StandingSample x = good(k * kPeriod);
    x.com_speed_mps = 0.0049;  // just below the limit
    s = m.update(x);
    ASSERT_FALSE(s.standing) << "at " << x.time_s;
    EXPECT_NEAR(s.window_max_speed_mps, 0.006, 1e-12);
    EXPECT_DOUBLE_EQ(s.last_fast_s, 2.001);
  }
  EXPECT_NE(describe_standing(s).find("6.00 mm/s at most over the last 1.0 s"), std::string::npos)
      << describe_standing(s);
  s = m.update(good(3.002));
  EXPECT_TRUE(s.standing) << describe_standing(s);
  EXPECT_NEAR(s.window_max_speed_mps, 0.0049, 1e-12);
  EXPECT_DOUBLE_EQ(s.standing_since_s, 3.002);
  // reset() forgets the watch.
  m.reset();
  EXPECT_EQ(m.update(good(3.003)).why_not, kNotStandingTooShort);
}

TEST(StandingMonitor, ThePostureHoldStandsOnTwoFeet) {
  const Scenario scenario = load_scenario(std::string(ICUB_SCENARIO_DIR) + "/standing.yaml");
  ScenarioRunner runner(scenario);
  StandingMonitor m;
  StandingStatus s;
  const double period = scenario.sim.period_s;
  for (int k = 1; k * period <= 1.2 + 1e-9; ++k) {
    runner.step();
    s = m.update(runner.simulator(), runner.kinematics());
  }
  EXPECT_TRUE(s.standing) << describe_standing(s);
  EXPECT_EQ(s.support, StandingSupport::kTwoFeet);
  EXPECT_GT(s.foot_load_fraction[0], 0.3);
  EXPECT_GT(s.foot_load_fraction[1], 0.3);
  EXPECT_NEAR(s.foot_load_fraction[0] + s.foot_load_fraction[1], 1.0, 0.02);
  EXPECT_LT(s.window_max_speed_mps, 0.005);
}

}  // namespace
}  // namespace icub::sim
