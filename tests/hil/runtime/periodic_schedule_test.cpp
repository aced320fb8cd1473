// hil/runtime/periodic_schedule.hpp: the overrun policies on made-up tick end times (exact: the
// grid, the skipped releases, the counters, the strict faults and their latching), and the real
// schedule loosely (releases on the grid, strictly increasing, never woken early; no wall-clock
// thresholds).
#include "hil/runtime/periodic_schedule.hpp"

#include <cstdint>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace icub::hil {
namespace {

constexpr std::int64_t kP = 1000;  // period of the made-up times, ns

OverrunConfig strict(int max_consecutive, std::int64_t hard_deadline_ns = 0) {
  OverrunConfig c;
  c.policy = OverrunPolicy::kStrict;
  c.max_consecutive_overruns = max_consecutive;
  c.hard_deadline_ns = hard_deadline_ns;
  return c;
}

TEST(ReleaseSchedule, OnTimeTicksFollowTheGrid) {
  ReleaseSchedule s(5000, kP, {});
  EXPECT_EQ(s.release_ns(), 5000);
  EXPECT_EQ(s.counters().releases, 1);
  ReleaseDecision d = s.on_tick_end(5300);
  EXPECT_EQ(d.release_ns, 6000);
  EXPECT_FALSE(d.overrun);
  EXPECT_EQ(d.tick_ns, 300);
  d = s.on_tick_end(6999);
  EXPECT_EQ(d.release_ns, 7000);
  d = s.on_tick_end(8000);  // ends exactly on the next release: on time, no sleep
  EXPECT_EQ(d.release_ns, 8000);
  EXPECT_FALSE(d.overrun);
  EXPECT_EQ(d.missed_periods, 0);
  EXPECT_EQ(d.lateness_ns, 0);
  EXPECT_EQ(s.counters().releases, 4);
  EXPECT_EQ(s.counters().overruns, 0);
  EXPECT_EQ(s.counters().worst_tick_ns, 1000);
  EXPECT_FALSE(s.faulted());
}

TEST(ReleaseSchedule, LenientSkipsTheMissedReleasesAndCounts) {
  ReleaseSchedule s(0, kP, {});
  ReleaseDecision d = s.on_tick_end(1001);  // 1 ns after the release at 1000
  EXPECT_TRUE(d.overrun);
  EXPECT_EQ(d.lateness_ns, 1);
  EXPECT_EQ(d.missed_periods, 1);
  EXPECT_EQ(d.release_ns, 2000);
  d = s.on_tick_end(5500);  // the tick of 2000 runs past 3000, 4000 and 5000
  EXPECT_TRUE(d.overrun);
  EXPECT_EQ(d.lateness_ns, 2500);
  EXPECT_EQ(d.missed_periods, 3);
  EXPECT_EQ(d.release_ns, 6000);
  d = s.on_tick_end(9000);  // past 7000 and 8000, exactly at 9000: the next starts at once
  EXPECT_EQ(d.lateness_ns, 2000);
  EXPECT_EQ(d.missed_periods, 2);
  EXPECT_EQ(d.release_ns, 9000);
  EXPECT_EQ(s.counters().overruns, 3);
  EXPECT_EQ(s.counters().missed_periods, 6);
  EXPECT_EQ(s.counters().worst_lateness_ns, 2500);
  EXPECT_EQ(s.counters().consecutive_overruns, 3);
  d = s.on_tick_end(9100);
  EXPECT_FALSE(d.overrun);
  EXPECT_EQ(s.counters().consecutive_overruns, 0);
  // Lenient never faults, however many overruns follow one another.
  for (int k = 0; k < 100; ++k) EXPECT_FALSE(s.on_tick_end(s.release_ns() + 3 * kP).fault);
  EXPECT_FALSE(s.faulted());
  EXPECT_EQ(s.counters().consecutive_overruns, 100);
}

TEST(ReleaseSchedule, ReleasesStayOnTheGridWhateverTheTicksTake) {
  // Tick durations from 0 to 4.5 periods (a fixed LCG): every release is start + k period, later
  // than the last and not before the tick's end, and the skipped releases are the missed ones.
  const std::int64_t start = 123456;
  ReleaseSchedule s(start, kP, {});
  std::uint64_t x = 12345;
  std::int64_t previous = start;
  for (int k = 0; k < 10000; ++k) {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    const std::int64_t duration = static_cast<std::int64_t>((x >> 33) % (4 * kP + kP / 2));
    const std::int64_t end = s.release_ns() + duration;
    const ReleaseDecision d = s.on_tick_end(end);
    ASSERT_EQ((d.release_ns - start) % kP, 0);
    ASSERT_GT(d.release_ns, previous);
    ASSERT_GE(d.release_ns, end);
    ASSERT_LE(d.release_ns - end, kP);
    if (d.overrun) {
      ASSERT_LT(d.release_ns - end, kP) << "the first release at or after the end";
    }
    ASSERT_EQ(d.overrun, d.missed_periods > 0);
    ASSERT_EQ((d.release_ns - previous) / kP, 1 + d.missed_periods);
    previous = d.release_ns;
  }
  const ScheduleCounters& c = s.counters();
  EXPECT_EQ(c.releases, 10001);
  EXPECT_EQ((previous - start) / kP, c.releases - 1 + c.missed_periods);
  EXPECT_GT(c.overruns, 0);
  EXPECT_LT(c.overruns, 10000);
  EXPECT_GE(c.missed_periods, c.overruns);
}

TEST(ReleaseSchedule, StrictFaultsAfterMoreThanNConsecutiveOverruns) {
  ReleaseSchedule s(0, kP, strict(2));
  EXPECT_FALSE(s.on_tick_end(1500).fault);  // overrun 1 (next release 2000)
  EXPECT_FALSE(s.on_tick_end(3500).fault);  // 2
  EXPECT_FALSE(s.on_tick_end(4200).fault);  // on time: the run is broken
  EXPECT_FALSE(s.on_tick_end(6500).fault);  // 1
  EXPECT_FALSE(s.on_tick_end(8500).fault);  // 2
  EXPECT_FALSE(s.faulted());
  const ReleaseDecision third = s.on_tick_end(10500);  // 3 > 2
  EXPECT_TRUE(third.overrun);
  EXPECT_TRUE(third.fault);
  EXPECT_TRUE(s.faulted());
  EXPECT_EQ(s.fault(), ScheduleFault::kConsecutiveOverruns);
  // Latched, and the grid goes on (the runner's safe stop still needs ticks).
  const ReleaseDecision later = s.on_tick_end(s.release_ns() + 10);
  EXPECT_FALSE(later.fault);
  EXPECT_EQ(later.release_ns, 12000);
  EXPECT_TRUE(s.faulted());
  EXPECT_EQ(s.fault(), ScheduleFault::kConsecutiveOverruns);
  EXPECT_STREQ(describe(s.fault()), "too many consecutive overruns");
}

TEST(ReleaseSchedule, StrictWithZeroToleranceFaultsOnTheFirstOverrun) {
  ReleaseSchedule s(0, kP, strict(0));
  EXPECT_FALSE(s.on_tick_end(999).fault);
  EXPECT_FALSE(s.on_tick_end(2000).fault);  // exactly on the release: not an overrun
  EXPECT_TRUE(s.on_tick_end(3001).fault);
  EXPECT_EQ(s.fault(), ScheduleFault::kConsecutiveOverruns);
}

TEST(ReleaseSchedule, HardDeadlineFaultsStrictAndIsCountedLenient) {
  ReleaseSchedule s(0, kP, strict(5, 800));
  EXPECT_FALSE(s.on_tick_end(800).fault);  // exactly the deadline: met
  const ReleaseDecision miss = s.on_tick_end(1000 + 801);
  EXPECT_FALSE(miss.overrun);
  EXPECT_TRUE(miss.deadline_miss);
  EXPECT_TRUE(miss.fault);
  EXPECT_EQ(s.fault(), ScheduleFault::kHardDeadline);
  // A later consecutive-overrun fault does not replace the first reason.
  for (int k = 0; k < 7; ++k) EXPECT_TRUE(s.on_tick_end(s.release_ns() + 2 * kP).overrun);
  EXPECT_EQ(s.fault(), ScheduleFault::kHardDeadline);
  EXPECT_EQ(s.counters().deadline_misses, 8);

  OverrunConfig lenient;
  lenient.hard_deadline_ns = 800;
  ReleaseSchedule l(0, kP, lenient);
  const ReleaseDecision d = l.on_tick_end(900);
  EXPECT_TRUE(d.deadline_miss);
  EXPECT_FALSE(d.fault);
  EXPECT_FALSE(l.faulted());
  EXPECT_EQ(l.counters().deadline_misses, 1);
}

TEST(ReleaseSchedule, RestartClearsCountersAndFault) {
  ReleaseSchedule s(0, kP, strict(0));
  EXPECT_TRUE(s.on_tick_end(5000).fault);
  ASSERT_TRUE(s.faulted());
  s.restart(100);
  EXPECT_FALSE(s.faulted());
  EXPECT_EQ(s.release_ns(), 100);
  EXPECT_EQ(s.start_ns(), 100);
  EXPECT_EQ(s.counters().releases, 1);
  EXPECT_EQ(s.counters().overruns, 0);
  EXPECT_EQ(s.on_tick_end(200).release_ns, 1100);
}

TEST(ReleaseSchedule, BadConfigurationsAreRefusedWithTheirValue) {
  try {
    ReleaseSchedule s(0, 0, {});
    ADD_FAILURE() << "a zero period was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("period_ns = 0 must be positive"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(ReleaseSchedule(0, -5, {}), std::invalid_argument);
  EXPECT_THROW(ReleaseSchedule(0, kP, strict(-1)), std::invalid_argument);
  EXPECT_THROW(ReleaseSchedule(0, kP, strict(1, -1)), std::invalid_argument);
  EXPECT_THROW(PeriodicSchedule(0), std::invalid_argument);
}

TEST(PeriodicSchedule, FiftyPeriodsOfOneMillisecondOnTheGrid) {
  constexpr std::int64_t kPeriod_ns = 1'000'000;
  PeriodicSchedule s(kPeriod_ns);
  s.start();
  const std::int64_t start = s.releases().start_ns();
  std::int64_t previous = start;
  for (int k = 0; k < 50; ++k) {
    const ReleaseDecision d = s.wait_next();
    const std::int64_t woke = monotonic_now_ns();
    ASSERT_EQ((d.release_ns - start) % kPeriod_ns, 0);
    ASSERT_GT(d.release_ns, previous);
    ASSERT_GE(woke, d.release_ns) << "woke before the release";
    ASSERT_EQ((d.release_ns - previous) / kPeriod_ns, 1 + d.missed_periods);
    previous = d.release_ns;
  }
  const ScheduleCounters& c = s.counters();
  EXPECT_EQ(c.releases, 51);
  EXPECT_EQ((previous - start) / kPeriod_ns, 50 + c.missed_periods);
  EXPECT_FALSE(s.faulted()) << "lenient by default";
  EXPECT_GE(s.worst_wakeup_latency_ns(), 0);
}

TEST(PeriodicSchedule, AStartInTheFutureIsTheFirstRelease) {
  constexpr std::int64_t kPeriod_ns = 1'000'000;
  PeriodicSchedule s(kPeriod_ns, strict(1000000));
  const std::int64_t start = monotonic_now_ns() + 5 * kPeriod_ns;
  s.start(start);
  const ReleaseDecision d = s.wait_next();  // the "tick" of `start` ends before it began
  EXPECT_EQ(d.release_ns, start + kPeriod_ns);
  EXPECT_FALSE(d.overrun);
  EXPECT_LT(d.tick_ns, 0);
  EXPECT_GE(monotonic_now_ns(), start + kPeriod_ns);
}

}  // namespace
}  // namespace icub::hil
